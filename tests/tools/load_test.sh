#!/usr/bin/env bash
# Load: 32 concurrent streaming clients for a bounded time against one server with a small
# horizon cache (--cache-mb 16, the demo terrain served windowed so the cache really
# evicts). No errors, no lost tiles, and the server's peak RSS within the budget plus a
# fixed overhead; the counts and the RSS are printed.
#   load_test.sh TERRALUX_SERVER TERRALUX_CLIENT TERRALUX_BAKE [RSS_LIMIT_MIB [SIDE]]
# RSS_LIMIT_MIB 0 prints the RSS without asserting it (the sanitizer build: ASan's shadow
# memory and quarantine are not the server's). Each client streams SIDE x SIDE tiles (4; the
# sanitizer build asks 2: the same 32 streams at once, a quarter of the work).
set -euo pipefail
server=$1 client=$2 bake=$3 rss_limit=${4:-416} side=${5:-4}
out=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill $pid 2>/dev/null; rm -rf "$out"' EXIT
"$bake" dem --dem demo:1024:3 --out "$out/terrain.tif" 2>/dev/null
source "$(dirname "$0")/server_lib.sh"
clients=32  # all from 127.0.0.1, one client to the per-client stream limit
start_server "$out/server.log" --tile-size 64 --workers 2 --cache-mb 16 --in-memory-mb 0 \
  --max-streams-per-client $clients \
  --terrain t="$out/terrain.tif"
# Each client streams a SIDE x SIDE region at its own place and sun.
for i in $(seq 0 $((clients - 1))); do
  (
    x=$(( (i * 5) % 13 )); y=$(( (i * 3) % 13 ))
    for round in 1; do
      "$client" --server "127.0.0.1:$port" lightmap --terrain t --sun $((i * 11 + round * 40)),25 \
        --tiles $x,$y,$((x + side - 1)),$((y + side - 1)) --out "$out/c$i" 2>> "$out/c$i.log" ||
        { echo "client $i round $round failed" >> "$out/failures"; exit 0; }
      n=$(ls "$out/c$i" | grep -c '^tile_')
      [ "$n" = $((side * side)) ] || echo "client $i round $round: $n tiles" >> "$out/failures"
      rm -rf "$out/c$i"
    done
  ) &
done
wait $(jobs -p | grep -v "^$pid$") 2>/dev/null || true
rss=$(awk '/VmHWM/ { print $2 }' /proc/$pid/status)
requests=$(grep -c '"rpc":"StreamLightmaps"' "$out/server.log" || true)
errors=$(grep '"rpc":"StreamLightmaps"' "$out/server.log" | grep -vc '"code":0' || true)
tiles=$(grep '"rpc":"StreamLightmaps"' "$out/server.log" | sed 's/.*"tiles":\([0-9]*\).*/\1/' | awk '{ s += $1 } END { print s }')
echo "$clients clients: $requests streams, $tiles tiles, $errors errors; server peak RSS $((rss / 1024)) MiB"
[ ! -f "$out/failures" ] || { cat "$out/failures"; echo "FAIL: lost tiles or failed clients"; exit 1; }
[ "$requests" = "$clients" ] && [ "$errors" = 0 ] && [ "$tiles" = $((clients * side * side)) ] ||
  { echo "FAIL: expected $clients streams of $((side * side)) tiles, no errors"; exit 1; }
# Budget 16 MiB of horizons, plus the held coarse levels, GDAL's 128 MiB block cache and the
# process (gRPC, 2 workers' scratch): 400 MiB is the fixed overhead allowed (416 in all).
[ "$rss_limit" = 0 ] || [ $((rss / 1024)) -lt "$rss_limit" ] ||
  { echo "FAIL: peak RSS over $rss_limit MiB (budget + overhead)"; exit 1; }
echo ok
