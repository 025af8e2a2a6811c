#!/usr/bin/env bash
# A refused request reaches the user: terralux-view --time on the demo terrain (no CRS, no
# --lat/--lon) ends headless within 5 s, non-zero, with the server's message on stderr; with
# --lat/--lon the same time gives a picture.
#   view_refusal_test.sh TERRALUX_SERVER TERRALUX_VIEW START_SERVER_SH
set -euo pipefail
server=$1 view=$2
out=$(mktemp -d)
trap 'kill $pid 2>/dev/null || true; rm -rf "$out"' EXIT
source "$3"

t0=$(date +%s.%N)
rc=0
timeout 20 "$view" --server "127.0.0.1:$port" --terrain demo --time 2024-06-21T12:00:00Z \
  --snapshot "$out/refused.png" --size 64x48 2> "$out/refused.log" || rc=$?
elapsed=$(echo "$(date +%s.%N) - $t0" | bc)
cat "$out/refused.log"
echo "refused: exit $rc after $elapsed s"
[ "$rc" -ne 0 ] || { echo "a refused request must exit non-zero"; exit 1; }
[ "$rc" -ne 124 ] || { echo "the viewer did not end (retrying a refused request?)"; exit 1; }
(( $(echo "$elapsed < 5" | bc) )) || { echo "took $elapsed s, over 5 s"; exit 1; }
grep -q "has no CRS" "$out/refused.log" || { echo "the server's message is not on stderr"; exit 1; }
[ ! -e "$out/refused.png" ] || { echo "a picture was written for a refused request"; exit 1; }

"$view" --server "127.0.0.1:$port" --terrain demo --time 2024-06-21T12:00:00Z --lat 46.5 \
  --lon 8 --snapshot "$out/placed.png" --size 64x48 --timeout 60 2> "$out/placed.log" ||
  { cat "$out/placed.log"; echo "--lat/--lon did not give --time a place"; exit 1; }
[ -s "$out/placed.png" ] || { echo "no picture with --lat/--lon"; exit 1; }
echo ok
