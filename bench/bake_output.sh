#!/usr/bin/env bash
# Where the time of `terralux-bake horizon` goes (read, horizons, write) and its peak RSS, for
# each output codec, in one run; with BASE=path/to/old/terralux-bake the old binary first.
#   bench/bake_output.sh [DEM]   (default ../shared/data/dem/bigtujunga_utm11_30m.tif)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
dem=${1:-$root/../shared/data/dem/bigtujunga_utm11_30m.tif}
bake=${BAKE:-$root/build/server/tools/terralux-bake}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Prints: label | read s | horizons s | write s | wall s | peak RSS MB | file MB
stage() { sed -n "s/.*$1 \([0-9.]*\) s.*/\1/p" "$work/err" | tail -1 | cut -c1-5; }
one() {
  local label=$1 exe=$2; shift 2
  /usr/bin/time -f "%e %M" -o "$work/time" "$exe" horizon --dem "$dem" --threads 2 \
    --out "$work/out.tif" "$@" 2>"$work/err"
  read -r wall rss <"$work/time"
  printf "| %s | %s | %s | %s | %s | %.0f | %.1f |\n" "$label" "$(stage "curvature [a-z]* in")" \
    "$(stage 'done in')" "$(stage 'written in')" "$wall" "$((rss / 1024))" \
    "$(awk -v b="$(stat -c %s "$work/out.tif")" 'BEGIN { print b / 1e6 }')"
}
echo "| run | read s | horizons s | write s | wall s | peak RSS MB | file MB |"
echo "|---|---|---|---|---|---|---|"
[ -n "${BASE:-}" ] && one "before (DEFLATE 1, pixel-interleaved)" "$BASE"
one "ZSTD 1 + PREDICTOR=3 (default)" "$bake"
GDAL_CACHEMAX=128 one "same, 128 MB block cache (the reader's; before streaming)" "$bake"
one "DEFLATE 1 + PREDICTOR=3" "$bake" --co COMPRESS=DEFLATE --co ZLEVEL=1
one "ZSTD 3 + PREDICTOR=3" "$bake" --co ZSTD_LEVEL=3
one "LZW + PREDICTOR=3" "$bake" --co COMPRESS=LZW
one "none" "$bake" --co COMPRESS=NONE
one "COG (ZSTD 1, overviews)" "$bake" --format COG
one "COG, OVERVIEWS=NONE" "$bake" --format COG --co OVERVIEWS=NONE
