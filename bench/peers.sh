#!/usr/bin/env bash
# terralux against its peers on the same DEM, with the same directions and distance, in one
# run: GRASS r.horizon (horizon angles) and SAGA's sky view factor (ta_lighting 3).
# Prints each tool's wall time, the time ratios, and how far the results agree.
#   bench/peers.sh [DEM]      (default ../shared/data/dem/bigtujunga_utm11_30m.tif)
# Needs a build (BUILD=build by default) and grass-core and saga (deploy/install-deps.sh).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
dem=$(realpath "${1:-$root/../shared/data/dem/bigtujunga_utm11_30m.tif}")
build=${BUILD:-$root/build}
dirs=16 step=22.5 dist=10000
bake=$build/server/tools/terralux-bake diff=$build/bench/raster_diff
for tool in grass saga_cmd "$bake" "$diff"; do
  command -v "$tool" >/dev/null || { echo "peers: $tool not found" >&2; exit 1; }
done
now() { date +%s.%N; }
secs() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# A geographic DEM goes to the UTM zone of its centre first: SAGA reads its cell size and
# RADIUS in the raster's units (degrees there), so only a metric grid compares like with like.
# Bilinear resampling, at the resolution gdalwarp picks (it keeps the sample count).
if gdalinfo "$dem" | grep -q '^GEOGCRS'; then
  centre=$(gdalinfo -json "$dem" | python3 -c \
    'import json, sys; print(*json.load(sys.stdin)["cornerCoordinates"]["center"])')
  read -r lon lat <<<"$centre"
  epsg=$(awk -v x="$lon" -v y="$lat" 'BEGIN { z = int((x + 180) / 6) + 1
    printf "%d%02d", (y >= 0 ? 326 : 327), z }')
  echo "geographic DEM: warped to EPSG:$epsg (UTM zone of its centre $lon, $lat), bilinear"
  gdalwarp -q -t_srs "EPSG:$epsg" -r bilinear -dstnodata -32768 "$dem" "$work/utm.tif"
  dem=$work/utm.tif
fi
echo "DEM: $dem ($(gdalinfo "$dem" | sed -n 's/^Size is //p') samples," \
  "$(gdalinfo "$dem" | sed -n 's/^Pixel Size = //p') m), $dirs directions, $dist m"

# terralux at the peers' radius (--max-distance, as r.horizon maxdistance and SAGA's RADIUS).
# Curvature off: neither peer models it. The peers' azimuths are the grid's, so terralux bakes
# the same grid without its CRS (a VRT): bands at grid azimuths, one run, as they compute; on
# the projected DEM itself it would label true azimuths and blend runs for the convergence.
gdal_translate -q -of VRT "$dem" "$work/grid.vrt"
perl -0pi -e 's/<SRS.*?<\/SRS>//s' "$work/grid.vrt"
grid=$work/grid.vrt
t0=$(now)
"$bake" horizon --dem "$grid" --directions $dirs --max-distance $dist --no-curvature --threads 1 \
  --out "$work/tl_hor.tif" 2>/dev/null
t1=$(now)
"$bake" horizon --dem "$grid" --directions $dirs --max-distance $dist --no-curvature --threads 2 \
  --out "$work/tl_hor2.tif" 2>/dev/null
t2=$(now)
"$bake" svf --dem "$grid" --directions $dirs --max-distance $dist --no-curvature --threads 2 \
  --out "$work/tl_svf.tif" 2>/dev/null
t3=$(now)

# GRASS r.horizon (one core), degrees. Its maps are named by the angle counter-clockwise
# from east (also with -c), so our azimuth phi is its (90 - phi) mod 360.
grass -c "$dem" "$work/grass/loc" -e >/dev/null 2>&1
g() { grass "$work/grass/loc/PERMANENT" --exec "$@" >/dev/null 2>&1; }
g r.in.gdal input="$dem" output=dem
t4=$(now)
g r.horizon -d elevation=dem step=$step maxdistance=$dist output=hor
t5=$(now)
maps=$(grass "$work/grass/loc/PERMANENT" --exec g.list raster pattern='hor_*' 2>/dev/null |
       grep '^hor_')

# SAGA sky view factor (its OpenMP threads: both cores), the same sectors and radius.
t6=$(now)
saga_cmd ta_lighting 3 -DEM "$dem" -SVF "$work/saga_svf.sdat" -RADIUS $dist -NDIRS $dirs \
  -METHOD 0 >/dev/null 2>&1
t7=$(now)

echo
echo "| tool | what | threads | seconds |"
echo "|---|---|---|---|"
echo "| terralux-bake horizon (sweep) | $dirs horizon bands | 1 | $(secs "$t0" "$t1") |"
echo "| terralux-bake horizon (sweep) | $dirs horizon bands | 2 | $(secs "$t1" "$t2") |"
echo "| GRASS r.horizon | $dirs horizon maps | 1 | $(secs "$t4" "$t5") |"
echo "| terralux-bake svf | sky view factor | 2 | $(secs "$t2" "$t3") |"
echo "| SAGA ta_lighting 3 | sky view factor | 2 | $(secs "$t6" "$t7") |"
echo
awk -v g="$(secs "$t4" "$t5")" -v t="$(secs "$t0" "$t1")" -v s="$(secs "$t6" "$t7")" \
    -v v="$(secs "$t2" "$t3")" 'BEGIN {
  printf "horizons, one core each: GRASS / terralux = %.1fx\n", g / t
  printf "sky view factor, two cores each: SAGA / terralux = %.1fx\n", s / v }'

echo
echo "Agreement (degrees for horizons, 10-cell border left out):"
for k in $(seq 0 $((dirs - 1))); do
  azimuth=$(awk -v k=$k -v s=$step 'BEGIN { print k * s }')
  ccw=$(awk -v a="$azimuth" 'BEGIN { x = 90 - a; while (x < 0) x += 360; print x }')
  m=$(for name in $maps; do
        awk -v n="$name" -v want="$ccw" 'BEGIN { a = substr(n, 5); gsub("_", ".", a);
          if (a + 0 == want + 0) print n }'
      done)
  [ -n "$m" ] || { echo "  azimuth $azimuth: no GRASS map at $ccw degrees"; continue; }
  grass "$work/grass/loc/PERMANENT" --exec r.out.gdal input="$m" output="$work/$m.tif" \
    format=GTiff --quiet >/dev/null 2>&1
  printf "  azimuth %5s (GRASS %s): %s\n" "$azimuth" "$m" \
    "$("$diff" "$work/tl_hor.tif" $((k + 1)) "$work/$m.tif" 1 --border 10)"
done
echo "Sky view factor, terralux vs SAGA: $("$diff" "$work/tl_svf.tif" 1 "$work/saga_svf.sdat" 1 --border 10)"
