#!/usr/bin/env bash
# The README's main job, end to end: terralux-server on the embedded demo terrain, the
# terralux client fetching a lightmap, a clean shutdown on SIGTERM.
set -euo pipefail
server=$1 client=$2 out=$(mktemp -d)
trap 'kill "$pid" 2>/dev/null || true; rm -rf "$out"' EXIT
source "$(dirname "$0")/start_server.sh"
"$client" --server "127.0.0.1:$port" info | grep -q "^demo: 512 x 512"
"$client" --server "127.0.0.1:$port" lightmap --terrain demo --sun 135,35 --out "$out/lm"
for f in mosaic.exr tile_L0_X0_Y0.exr tile_L0_X1_Y1.exr; do
  [ -s "$out/lm/$f" ] || { echo "missing $f"; exit 1; }
done
# A bad request fails with the server's message and a non-zero exit.
if "$client" --server "127.0.0.1:$port" lightmap --terrain nope --sun 1,2 --out "$out/x" 2>"$out/err"; then
  echo "unknown terrain accepted"; exit 1
fi
grep -q "unknown terrain 'nope'" "$out/err"
# Adaptive quality from the command line: every tile planned and reported.
"$client" --server "127.0.0.1:$port" lightmap --terrain demo --sun 135,35 --out "$out/adaptive" \
  --horizon-tolerance 1 --interreflection-tolerance 0.01 2>"$out/adaptive.err"
grep -Eq "directions per tile ([0-9]+x[0-9]+, )*[0-9]+x[0-9]+ .*far field left out on [0-4], interreflection on [0-4]" "$out/adaptive.err"
[ -s "$out/adaptive/mosaic.exr" ] || { echo "adaptive: missing mosaic"; exit 1; }
if "$client" --server "127.0.0.1:$port" lightmap --terrain demo --sun 135,35 --out "$out/x" \
    --interreflection-tolerance 2 2>"$out/err"; then
  echo "interreflection tolerance 2 accepted"; exit 1
fi
grep -q "interreflection_tolerance must be in" "$out/err"
kill -TERM "$pid"
wait "$pid"  # exit status 0 after a graceful shutdown
[ "$(grep -c '"rpc":"StreamLightmaps","terrain":"demo","tiles":4,"code":0' "$out/server.log")" = 2 ]
echo "demo end to end: ok"
