#!/usr/bin/env bash
# ctest: terralux-bake horizons against GRASS r.horizon on bigtujunga_utm11_30m.tif, 16
# directions, 10 km, 10-cell border left out. Asserts the median and 95th percentile of the
# absolute difference (degrees), pooled over all directions and over the axes and diagonals. Skipped (77) without
# GRASS or the DEM outside CI, failed in CI.
#   grass_agreement_test.sh TERRALUX_BAKE RASTER_DIFF DEM_DIR
set -euo pipefail
bake=$1 diff=$2 dem=$3/bigtujunga_utm11_30m.tif
# CI (CI set) always has the shared DEMs and GRASS: there a missing one fails (ci_lib.sh).
source "$(dirname "$0")/../tests/ci_lib.sh"
[ -f "$dem" ] || missing "DEM $dem"
command -v grass >/dev/null || missing "grass (grass-core)"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
dirs=16 step=22.5 dist=10000

# r.horizon's angles are grid angles: on this UTM raster they are off true north by the
# meridian convergence (-0.76 to -0.54 degrees), and our bands name true azimuths.
# Compare like with like: our horizons of the same grid read as a local grid (its CRS dropped
# from a VRT), whose azimuths are the grid's.
gdal_translate -q -of VRT "$dem" "$work/grid.vrt"
perl -0pi -e 's/<SRS.*?<\/SRS>//s' "$work/grid.vrt"
"$bake" horizon --dem "$work/grid.vrt" --directions $dirs --no-curvature --out "$work/tl.tif" 2>/dev/null
grass -c "$dem" "$work/loc" -e >/dev/null 2>&1
g() { grass "$work/loc/PERMANENT" --exec "$@" >/dev/null 2>&1; }
g r.in.gdal input="$dem" output=dem
g r.horizon -d elevation=dem step=$step maxdistance=$dist output=hor
# GRASS names maps by the angle counter-clockwise from east: our azimuth phi is its
# (90 - phi) mod 360. Stack them in our order so band k matches band k.
maps=()
for k in $(seq 0 $((dirs - 1))); do
  ccw=$(awk -v a="$(awk -v k=$k -v s=$step 'BEGIN { print k * s }')" \
    'BEGIN { x = 90 - a; while (x < 0) x += 360; printf "%05.1f", x }' | tr . _)
  g r.out.gdal input="hor_$ccw" output="$work/g$k.tif" format=GTiff
  [ -f "$work/g$k.tif" ] || { echo "FAIL: no GRASS map hor_$ccw"; exit 1; }
  maps+=("$work/g$k.tif")
done
gdalbuildvrt -q -separate "$work/grass.vrt" "${maps[@]}"
# The axes and diagonals (even k), where GRASS's ray march lands on grid samples, and all 16.
gdalbuildvrt -q -separate "$work/grass_even.vrt" $(for k in 0 2 4 6 8 10 12 14; do echo "${maps[$k]}"; done)
gdal_translate -q -of VRT $(for k in 1 3 5 7 9 11 13 15; do echo "-b $k"; done) "$work/tl.tif" "$work/tl_even.vrt"
all=$("$diff" "$work/tl.tif" all "$work/grass.vrt" all --border 10)
even=$("$diff" "$work/tl_even.vrt" all "$work/grass_even.vrt" all --border 10)
echo "terralux vs GRASS r.horizon (degrees), all 16 directions: $all"
echo "terralux vs GRASS r.horizon (degrees), axes and diagonals: $even"
field() { echo "$1" | sed "s/.*\"$2\": \([0-9.]*\).*/\1/"; }
# Required. Axes and diagonals: median under 0.05 and 95th percentile under 1 degree. All
# directions: median under 0.2 and p95 under 4.5 degrees; the 8 directions between the axes
# and diagonals are where GRASS itself is off by a degree on average (docs/peers.md: 1.26
# degrees from our exact reference where our sweep is 0.04).
awk -v m="$(field "$even" median)" -v p="$(field "$even" p95)" 'BEGIN { exit !(m < 0.05 && p < 1.0) }' ||
  { echo "FAIL: axes and diagonals out of bounds"; exit 1; }
awk -v m="$(field "$all" median)" -v p="$(field "$all" p95)" 'BEGIN { exit !(m < 0.2 && p < 4.5) }' ||
  { echo "FAIL: all directions out of bounds"; exit 1; }
echo "ok"
