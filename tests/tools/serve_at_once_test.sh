#!/usr/bin/env bash
# terralux-server serves a 20000 x 20000 raster without overviews (a VRT of one
# real DEM repeated, 1.6 GB as heights) within 10 s of start (CPU time), and its first
# level-0 tile.
# Reading every sample first took half a minute (7 minutes for 40000 x 40000).
#   serve_at_once_test.sh TERRALUX_SERVER PYTHONPATH DEM
set -euo pipefail
server=$1 pythonpath=$2 dem=$3
source "$(dirname "$0")/../ci_lib.sh"
[ -f "$dem" ] || missing "DEM $dem"
out=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill $pid 2>/dev/null; rm -rf "$out"' EXIT
{
  echo '<VRTDataset rasterXSize="20000" rasterYSize="20000">'
  echo '<GeoTransform>0, 30, 0, 0, 0, -30</GeoTransform><VRTRasterBand dataType="Float32" band="1">'
  for ((y = 0; y < 20000; y += 1200)); do for ((x = 0; x < 20000; x += 1200)); do
    echo "<SimpleSource><SourceFilename>$dem</SourceFilename><SourceBand>1</SourceBand>"
    echo "<SrcRect xOff=\"0\" yOff=\"0\" xSize=\"1200\" ySize=\"1200\"/><DstRect xOff=\"$x\" yOff=\"$y\" xSize=\"1200\" ySize=\"1200\"/></SimpleSource>"
  done; done
  echo '</VRTRasterBand></VRTDataset>'
} > "$out/big.vrt"
# Serving within 10 s of CPU time (the wall time is the shared machine's load as much; it
# is printed, and bounded by 60 s).
source "$(dirname "$0")/server_lib.sh"
t0=$(date +%s.%N)
START_TENTHS=600 start_server "$out/server.log" --in-memory-mb 0 --workers 2 ${EXTRA_SERVER_ARGS:-} \
  --terrain big="$out/big.vrt"
t1=$(date +%s.%N)
read -r utime stime < <(awk '{ print $14, $15 }' "/proc/$pid/stat")
grep "terrain 'big'" "$out/server.log"
awk -v a="$t0" -v b="$t1" -v cpu=$(( (utime + stime) )) -v tck="$(getconf CLK_TCK)" 'BEGIN {
  printf "serving after %.1f s, %.1f s of CPU\n", b - a, cpu / tck; exit !(cpu / tck < 10) }' ||
  { echo "FAIL: more than 10 s of CPU before serving"; exit 1; }
PYTHONPATH="$pythonpath" /usr/bin/python3 - "$port" <<'PY'
import sys, time
import grpc
from terralux.v1 import terralux_pb2 as pb, terralux_pb2_grpc as rpc
stub = rpc.TerraluxStub(grpc.insecure_channel(f"127.0.0.1:{sys.argv[1]}"))
t0 = time.perf_counter()
tile = stub.GetLightmap(pb.GetLightmapRequest(terrain="big", tile=pb.TileId(level=0, x=40, y=40),
    lighting=pb.LightingParameters(sun=pb.SunDirection(azimuth_deg=135, elevation_deg=10))), timeout=60)
print(f"first level-0 tile: {tile.width} x {tile.height} in {time.perf_counter() - t0:.2f} s")
assert tile.width == 257 and tile.height == 257 and len(tile.data) > 0, "empty tile"
PY
echo ok
