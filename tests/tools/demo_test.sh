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
kill -TERM "$pid"
wait "$pid"  # exit status 0 after a graceful shutdown
grep -q '"rpc":"StreamLightmaps","terrain":"demo","tiles":4,"code":0' "$out/server.log"
echo "demo end to end: ok"
