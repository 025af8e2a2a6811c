#!/usr/bin/env bash
# terralux-view --gpu-relight end to end on the demo terrain: after the tiles arrived, an hour
# later costs no RPC (counted by the client library) and the picture equals the one drawn
# from the server's lightmaps for the same time, with the sun's horizon interpolated as the
# GPU relight takes it; the window runs with it.
#   view_gpu_relight_test.sh TERRALUX_SERVER TERRALUX_VIEW START_SERVER_SH
set -euo pipefail
server=$1 view=$2
out=$(mktemp -d)
trap 'kill $pid 2>/dev/null || true; rm -rf "$out"' EXIT
source "$3"
common=(--server "127.0.0.1:$port" --terrain demo --time 2024-06-21T08:00:00Z --lat 46.5
        --lon 8 --size 320x200 --detail 0 --measure-relight --frames 2)

"$view" "${common[@]}" --gpu-relight --snapshot "$out/gpu.png" > "$out/gpu.json" 2> "$out/gpu.log" ||
  { cat "$out/gpu.log"; exit 1; }
"$view" "${common[@]}" --sun-horizon interpolated --snapshot "$out/server.png" > "$out/server.json" 2> "$out/server.log" ||
  { cat "$out/server.log"; exit 1; }
cat "$out/gpu.json" "$out/server.json"
grep -q '"rpcs": 0}' "$out/gpu.json" || { echo "the GPU relight made RPCs for a new time"; exit 1; }
grep -q '"rpcs": 0}' "$out/server.json" && { echo "the lightmap path made no RPC: the count is broken"; exit 1; }
PYTHONPATH="$(dirname "$0")" /usr/bin/python3 - "$out/gpu.png" "$out/server.png" <<'PY'
import sys
from png_pixels import pixels
(_, _, g), (_, _, s) = pixels(sys.argv[1]), pixels(sys.argv[2])
d = sorted(abs(x - y) for x, y in zip(g, s))
mean, worst = sum(d) / len(d), d[-1]
print(f"GPU relight against lightmaps, 8-bit picture: mean {mean:.3f}, p99 {d[int(0.99 * (len(d) - 1))]}, max {worst}")
assert mean <= 0.5 and worst <= 4, "the pictures differ"
PY

# The window relights every frame while the day runs: 8 frames under a virtual X server.
xvfb-run -a -s "-screen 0 800x600x24" "$view" --server "127.0.0.1:$port" --terrain demo \
  --time 2024-06-21T08:00:00Z --lat 46.5 --lon 8 --size 400x300 --gpu-relight --frames 8 \
  > "$out/window.json" 2> "$out/window.log" || { cat "$out/window.log"; exit 1; }
grep -q '"frames": 8' "$out/window.json" || { echo "the window did not render 8 frames"; exit 1; }
echo ok
