#!/usr/bin/env bash
# ctest: the conversion of GRASS r.horizon's maps into our horizons (peer_import.h: names
# counter-clockwise from east, degrees) on an analytic scene, a plane rising 20 degrees
# towards azimuth 30: on the four axes the converted horizons must equal the exact
# atan(tan 20 cos(phi - 30)) within 0.01 degrees, so a mirrored or turned azimuth mapping,
# or radians for degrees, fails. A few seconds. Prints "skipped" without GRASS.
#   grass_conversion_test.sh PEER_SCORE
set -euo pipefail
score=$1
source "$(dirname "$0")/../tests/ci_lib.sh"
command -v grass >/dev/null || missing "grass (grass-core)"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$score" plane "$work/plane.tif"
# Any projected CRS: the plane has none, r.in.gdal -o takes it as the location's metres.
grass -c EPSG:32611 "$work/loc" -e >/dev/null 2>&1
cat > "$work/run.sh" <<'SH'
set -euo pipefail
r.in.gdal -o input="$1/plane.tif" output=dem --quiet
g.region raster=dem
r.horizon -d elevation=dem step=22.5 maxdistance=11000 output=hor --quiet
mkdir "$1/grass"
for m in $(g.list raster pattern='hor_*'); do
  r.out.gdal input="$m" output="$1/grass/$m.tif" format=GTiff --quiet 2>/dev/null
done
SH
grass "$work/loc/PERMANENT" --exec bash "$work/run.sh" "$work" >/dev/null 2>&1 ||
  { echo "FAIL: GRASS r.horizon did not run"; exit 1; }
"$score" check-plane "$work/grass" && echo ok
