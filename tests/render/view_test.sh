#!/usr/bin/env bash
# terralux-view end to end against a local terralux-server on the demo terrain:
# a headless snapshot through EGL (a PNG of the requested size, with terrain in it), and a
# GLFW window under Xvfb that opens, renders frames and closes cleanly.
#   view_test.sh TERRALUX_SERVER TERRALUX_VIEW START_SERVER_SH
set -euo pipefail
server=$1 view=$2
out=$(mktemp -d)
trap 'kill $pid 2>/dev/null || true; rm -rf "$out"' EXIT
source "$3"

"$view" --server "127.0.0.1:$port" --snapshot "$out/snap.png" --size 320x200 --frames 3 \
  > "$out/snap.json" 2> "$out/snap.log" || { cat "$out/snap.log"; exit 1; }
cat "$out/snap.json"
PYTHONPATH="$(dirname "$0")" /usr/bin/python3 - "$out/snap.png" <<'PY'
import sys
from png_pixels import pixels
w, h, flat = pixels(sys.argv[1])
assert (w, h) == (320, 200), (w, h)
rows = [flat[y * w * 3:(y + 1) * w * 3] for y in range(h)]
# The sky background is (0.55, 0.68, 0.85); terrain must fill a good part of the picture.
bg = (round(0.55 * 255), round(0.68 * 255), round(0.85 * 255))
terrain = sum(1 for r in rows for x in range(w) if abs(r[3 * x] - bg[0]) + abs(r[3 * x + 1] - bg[1]) + abs(r[3 * x + 2] - bg[2]) > 6)
print(f"snapshot: {w} x {h}, {100 * terrain / (w * h):.1f} % terrain")
assert terrain > 0.3 * w * h, "too little terrain in the picture"
PY

# The window: 20 frames under a virtual X server, then a clean exit.
xvfb-run -a -s "-screen 0 800x600x24" "$view" --server "127.0.0.1:$port" --size 400x300 \
  --frames 20 > "$out/window.json" 2> "$out/window.log" || { cat "$out/window.log"; exit 1; }
cat "$out/window.json"
grep -q '"frames": 20' "$out/window.json" || { echo "the window did not render 20 frames"; exit 1; }
echo ok
