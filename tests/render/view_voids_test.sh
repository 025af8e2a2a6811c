#!/usr/bin/env bash
# terralux-view on real SRTM with voids (N46E008, the Alps: 1201 x 1201, voids on steep
# slopes), headless, in both paths (the server's lightmaps, --gpu-relight), against the same
# DEM filled beforehand with gdal_fillnodata.py -md 100 and viewed the same way: voids drawn
# as ground (the default --void-fill 100) differ from it by at most 1.5 of 255 on average, at
# most 0.3 % of pixels by more than 40, and no pixel is black. The same view with
# --void-fill 0 must fail those bounds, so that the comparison can see voids at all.
# Writes the pictures to $VOIDS_PICTURES when set (docs/voids.md's images).
#   view_voids_test.sh TERRALUX_SERVER TERRALUX_VIEW DEM_DIR
set -euo pipefail
server=$1 view=$2 dem=$3/N46E008.tif
source "$(dirname "$0")/../ci_lib.sh"
source "$(dirname "$0")/../tools/server_lib.sh"
[ -f "$dem" ] || missing "$dem"
out=$(mktemp -d)
pids=()
trap 'kill "${pids[@]}" 2>/dev/null || true; rm -rf "$out"' EXIT
gdal_fillnodata.py -q -md 100 "$dem" "$out/filled.tif"
start_server "$out/holed.log" --terrain "alps=$dem" --workers 2
pids+=("$pid"); holed=$port
start_server "$out/filled.log" --terrain "alps=$out/filled.tif" --workers 2
pids+=("$pid"); filled=$port
common=(--terrain alps --time 2024-12-21T09:30:00Z --size 480x300 --detail 0 --max-tiles 64
        --timeout 240)
snap() {  # snap PORT NAME [OPTIONS...]
  local p=$1 name=$2
  shift 2
  "$view" --server "127.0.0.1:$p" "${common[@]}" "$@" --snapshot "$out/$name.png" \
    > "$out/$name.json" 2> "$out/$name.log" || { cat "$out/$name.log"; exit 1; }
}
for path in lightmaps gpu; do
  extra=()
  [ "$path" = gpu ] && extra=(--gpu-relight)
  snap "$filled" "$path-gdal" "${extra[@]}"
  snap "$holed" "$path-filled" "${extra[@]}"
  snap "$holed" "$path-unfilled" "${extra[@]}" --void-fill 0
done
snap "$holed" shown --show-voids
if [ -n "${VOIDS_PICTURES:-}" ]; then
  mkdir -p "$VOIDS_PICTURES"
  cp "$out"/lightmaps-unfilled.png "$out"/lightmaps-filled.png "$out"/gpu-unfilled.png \
     "$out"/shown.png "$VOIDS_PICTURES"/
fi
PYTHONPATH="$(dirname "$0")" /usr/bin/python3 - "$out" <<'PY'
import sys
from png_pixels import pixels
out = sys.argv[1]

def compare(a, b):
    wa, ha, pa = pixels(f"{out}/{a}.png")
    wb, hb, pb = pixels(f"{out}/{b}.png")
    assert (wa, ha) == (wb, hb)
    n = wa * ha
    mean = sum(abs(x - y) for x, y in zip(pa, pb)) / len(pa)
    off = sum(1 for i in range(n) if max(abs(pa[3 * i + c] - pb[3 * i + c]) for c in range(3)) > 40)
    black = sum(1 for i in range(n) if max(pa[3 * i:3 * i + 3]) < 8)
    print(f"{a} against {b}: mean {mean:.2f} of 255, {100 * off / n:.2f} % of pixels off by > 40, "
          f"{100 * black / n:.2f} % black")
    return mean, off / n, black

ok = True
for path in ("lightmaps", "gpu"):
    mean, off, black = compare(f"{path}-filled", f"{path}-gdal")
    ok &= mean <= 1.5 and off <= 0.003 and black == 0
    mean, off, black = compare(f"{path}-unfilled", f"{path}-gdal")
    # Without the fill the voids show: the bounds above must not hold.
    if mean <= 1.5 and off <= 0.003 and black == 0:
        print(f"{path}: the view without the fill passes too: the comparison sees no voids")
        ok = False
wa, ha, shown = pixels(f"{out}/shown.png")
# Magenta, whatever the light: red and blue well above green (no ground colour is).
tinted = sum(1 for i in range(wa * ha) if shown[3 * i] > shown[3 * i + 1] + 40 and shown[3 * i + 2] > shown[3 * i + 1] + 30)
print(f"--show-voids: {100 * tinted / (wa * ha):.2f} % of pixels tinted")
# Voids are 7.2 % of the DEM: a tint over the whole terrain would be far more.
ok &= 0.002 * wa * ha < tinted < 0.15 * wa * ha
sys.exit(0 if ok else 1)
PY
echo ok
