#!/usr/bin/env bash
# Bad input against a running terralux-server: a truncated GeoTIFF, one with damaged
# compressed blocks, a file that is no raster, a FIFO and a VRT of 2^31 - 1 samples a side are each
# left out at start with a message naming the file and the problem (every block is read once
# when the coarse levels are built), a raster of nothing but voids serves nodata, and absurd
# requests get INVALID_ARGUMENT or RESOURCE_EXHAUSTED, while the good terrain is served
# throughout.
#   bad_input_test.sh TERRALUX_SERVER TERRALUX_BAKE PYTHONPATH
set -euo pipefail
server=$1 bake=$2 pythonpath=$3
out=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill $pid 2>/dev/null; rm -rf "$out"' EXIT

"$bake" dem --dem demo:600 --out "$out/good.tif" 2>/dev/null
size=$(stat -c %s "$out/good.tif")
head -c $((size / 3)) "$out/good.tif" > "$out/truncated.tif"
echo "not a raster" > "$out/text.tif"
# Damage: zeros over a stretch in the middle of the compressed blocks.
cp "$out/good.tif" "$out/damaged.tif"
/usr/bin/python3 - "$out/damaged.tif" <<'PY'
import sys
p = sys.argv[1]
data = bytearray(open(p, "rb").read())
for i in range(len(data) // 2, len(data) // 2 + 20000):
    data[i] = 0
open(p, "wb").write(bytes(data))
PY
# A header claiming 2^31 - 1 samples a side (the server once died of std::bad_alloc on it).
cat > "$out/huge.vrt" <<'VRT'
<VRTDataset rasterXSize="2147483647" rasterYSize="2147483647">
  <GeoTransform>0, 30, 0, 0, 0, -30</GeoTransform>
  <VRTRasterBand dataType="Float32" band="1"/>
</VRTDataset>
VRT
# A FIFO where a raster should be: refused at once, not opened (which would block the load).
mkfifo "$out/fifo.tif"
# Every sample the declared nodata.
gdal_translate -q -scale 0 100000 -9999 -9999 -a_nodata -9999 "$out/good.tif" "$out/voids.tif"

source "$(dirname "$0")/server_lib.sh"
start_server "$out/server.log" --tile-size 64 --in-memory-mb 0 --terrain damaged="$out/damaged.tif" \
  --terrain truncated="$out/truncated.tif" --terrain text="$out/text.tif" \
  --terrain voids="$out/voids.tif" --terrain huge="$out/huge.vrt" --terrain fifo="$out/fifo.tif" \
  --terrain good="$out/good.tif"
grep "left out" "$out/server.log"
for t in text.tif truncated.tif damaged.tif "huge.vrt: its size, 2147483647 x 2147483647 cells" \
    "fifo.tif: not a regular file"; do
  grep -q "terrain ${t%%.*}=.*left out: .*$t" "$out/server.log" || { echo "FAIL: no message for $t"; exit 1; }
done

PYTHONPATH="$pythonpath" /usr/bin/python3 - "$port" <<'PY'
import sys
import grpc
from terralux.v1 import terralux_pb2 as pb, terralux_pb2_grpc as rpc

stub = rpc.TerraluxStub(grpc.insecure_channel(f"127.0.0.1:{sys.argv[1]}"))
names = {t.name: t for t in stub.ListTerrains(pb.ListTerrainsRequest(), timeout=30).terrains}
print("served:", sorted(names))
sun = pb.LightingParameters(sun=pb.SunDirection(azimuth_deg=135, elevation_deg=30))

def lightmap(terrain, x, y, level=0):
    try:
        stub.GetLightmap(pb.GetLightmapRequest(terrain=terrain, tile=pb.TileId(level=level, x=x, y=y),
                                               lighting=sun), timeout=60)
        return grpc.StatusCode.OK
    except grpc.RpcError as e:
        return e.code()

assert sorted(names) == ["good", "voids"], "damaged and unreadable rasters must be left out"
assert lightmap("good", 0, 0) == grpc.StatusCode.OK, "the server must serve the others"
assert lightmap("damaged", 0, 0) == grpc.StatusCode.NOT_FOUND

# All voids: tiles come back, every sample nodata.
e = stub.GetElevationTile(pb.GetElevationTileRequest(terrain="voids", tile=pb.TileId(level=0, x=1, y=1)), timeout=60)
# An inner tile at tile size 64 covers 65 x 65 samples; all([]) would pass an empty tile.
assert (e.width, e.height, len(e.heights)) == (65, 65, 65 * 65), (e.width, e.height, len(e.heights))
voids = sum(h != h for h in e.heights)
assert voids == 65 * 65, f"an all-void raster must give nodata everywhere: {voids} of {65 * 65} NaN"
assert lightmap("voids", 1, 1) == grpc.StatusCode.OK
v = names["voids"]
assert v.min_height != v.min_height and v.max_height != v.max_height, \
    f"an all-void raster's height range must be NaN, not {v.min_height} to {v.max_height}"
print(f"voids: {len(e.heights)} samples, all nodata; its lightmap served; height range NaN")

# Absurd requests.
assert lightmap("good", 10**9, 0) == grpc.StatusCode.INVALID_ARGUMENT
assert lightmap("good", 0, 0, level=99) == grpc.StatusCode.INVALID_ARGUMENT
try:
    for _ in stub.StreamLightmaps(pb.StreamLightmapsRequest(terrain="good", level=0, x0=0, y0=0, x1=10**6,
                                                            y1=10**6, lighting=sun), timeout=30):
        pass
    raise AssertionError("a huge region must be refused")
except grpc.RpcError as err:
    assert err.code() in (grpc.StatusCode.RESOURCE_EXHAUSTED, grpc.StatusCode.INVALID_ARGUMENT), err.code()
assert lightmap("good", 1, 1) == grpc.StatusCode.OK
print("absurd requests refused; the good terrain still served")
PY
kill -0 $pid || { echo "FAIL: the server died"; exit 1; }
echo ok
