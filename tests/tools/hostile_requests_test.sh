#!/usr/bin/env bash
# Requests an adversary would send, against a running terralux-server: names that
# try to forge or flood the JSON log, NaN and unknown enum values, a terrain whose heights
# overflow. Each must get the right status with a
# message that names the problem and no server path, and every line of the log must parse as
# JSON with the client's name intact.
#   hostile_requests_test.sh TERRALUX_SERVER TERRALUX_BAKE PYTHONPATH
set -euo pipefail
server=$1 bake=$2 pythonpath=$3
out=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill $pid 2>/dev/null; rm -rf "$out"' EXIT

# A checkerboard of +-3e38 m: finite heights whose differences overflow to infinity.
/usr/bin/python3 - "$out/overflow.asc" <<'PY'
import sys
n = 40
with open(sys.argv[1], "w") as f:
    f.write(f"ncols {n}\nnrows {n}\nxllcorner 0\nyllcorner 0\ncellsize 30\n")
    for r in range(n):
        f.write(" ".join("3e38" if (r + c) % 2 else "-3e38" for c in range(n)) + "\n")
PY
"$bake" dem --dem demo:300 --out "$out/windowed.tif" 2>/dev/null

source "$(dirname "$0")/server_lib.sh"
start_server "$out/server.log" --tile-size 64 --in-memory-mb 0 --allow-open-mutations \
  --terrain overflow="$out/overflow.asc" --terrain windowed="$out/windowed.tif"

PYTHONPATH="$pythonpath" /usr/bin/python3 - "$port" "$out" <<'PY'
import json, math, os, struct, sys
import grpc
from terralux.v1 import terralux_pb2 as pb, terralux_pb2_grpc as rpc

port, out = sys.argv[1], sys.argv[2]
channel = grpc.insecure_channel(f"127.0.0.1:{port}",
                                options=[("grpc.max_send_message_length", 8 << 20)])
stub = rpc.TerraluxStub(channel)
sun = pb.LightingParameters(sun=pb.SunDirection(azimuth_deg=135, elevation_deg=30))

def call(f, *args):
    try:
        r = f(*args, timeout=60)
        if hasattr(r, "__iter__") and not hasattr(r, "ByteSize"):
            list(r)
        return grpc.StatusCode.OK, ""
    except grpc.RpcError as e:
        return e.code(), e.details() or ""

def expect(what, got, code, *words):
    c, msg = got
    assert c == code, f"{what}: {c} {msg!r}, expected {code}"
    for w in words:
        assert w in msg, f"{what}: message {msg!r} does not name {w!r}"
    assert out not in msg, f"{what}: the message shows a server path: {msg!r}"
    print(f"{what}: {c.name} {msg[:100]!r}")

def lightmap(terrain, lighting=sun, x=0, y=0):
    return call(stub.GetLightmap, pb.GetLightmapRequest(terrain=terrain, tile=pb.TileId(x=x, y=y),
                                                        lighting=lighting))

# Names that would forge a log line, cut one, or flood the log.
forged = 'x","code":0,"seconds":0}\n{"rpc":"DeformTerrain","terrain":"demo","tiles":1,"code":0}'
nul = "before\0after"
huge = "n" * (3_900_000)
names = [forged, nul, "\u00e9t\u00e9\u2603", huge]
for name in names[:3]:
    expect("unknown name", lightmap(name), grpc.StatusCode.NOT_FOUND, "unknown terrain")
c, msg = lightmap(huge)
expect("3.9 MB name", (c, msg), grpc.StatusCode.NOT_FOUND, "unknown terrain", "3900000 bytes")
assert len(msg) < 200, f"the status message echoes the name: {len(msg)} bytes"

# Derived and enum inputs are validated like the direct ones.
expect("NaN azimuth_end_deg", call(stub.StreamLightmaps, pb.StreamLightmapsRequest(
    terrain="windowed", x0=0, y0=0, x1=0, y1=0, lighting=sun, steps=2, azimuth_end_deg=math.nan)),
    grpc.StatusCode.INVALID_ARGUMENT, "azimuth_end_deg")
bad_encoding = pb.LightingParameters()
bad_encoding.CopyFrom(sun)
bad_encoding.encoding = 99
expect("encoding 99", lightmap("windowed", bad_encoding), grpc.StatusCode.INVALID_ARGUMENT, "encoding")
expect("deform mode 99", call(stub.DeformTerrain, pb.DeformTerrainRequest(
    terrain="overflow", x0=0, y0=0, width=1, height=1, heights=[1.0], mode=99)),
    grpc.StatusCode.INVALID_ARGUMENT, "mode")

# Requests that cannot be parsed (garbage, a string that is not UTF-8): INVALID_ARGUMENT
# saying so (gRPC's own answer was UNIMPLEMENTED with no message), on unary and streaming
# methods alike; protobuf's raw "[libprotobuf ERROR" lines stay out of the log (checked below).
for method, streaming in [("GetTerrain", False), ("GetLightmap", False), ("StreamLightmaps", True)]:
    make = channel.unary_stream if streaming else channel.unary_unary
    raw = make(f"/terralux.v1.Terralux/{method}", request_serializer=lambda b: b,
               response_deserializer=lambda b: b)
    for what, payload in [("garbage", b"\xff\xff\xff\xff"), ("not UTF-8", b"\x0a\x03\xff\xfe\xfd")]:
        def send():
            r = raw(payload, timeout=10)
            return list(r) if streaming else r
        expect(f"{method}, {what}", call(lambda timeout: send()), grpc.StatusCode.INVALID_ARGUMENT,
               "could not be parsed")

# A call whose deadline passes while it runs is logged as DEADLINE_EXCEEDED (checked below).
try:
    for _ in stub.StreamLightmaps(pb.StreamLightmapsRequest(terrain="windowed", x0=0, y0=0, x1=4,
                                                            y1=4, lighting=sun, steps=20,
                                                            azimuth_end_deg=300), timeout=0.3):
        pass
except grpc.RpcError as e:
    assert e.code() == grpc.StatusCode.DEADLINE_EXCEEDED, e.code()

# Heights whose differences overflow: an error with a reason, never an OK tile of NaN. With
# the sun's horizon interpolated the lightmap comes out non-finite and is refused.
interpolated = pb.LightingParameters()
interpolated.CopyFrom(sun)
interpolated.sun_horizon = pb.SUN_HORIZON_INTERPOLATED
expect("+-3e38 checkerboard, interpolated sun horizon", lightmap("overflow", interpolated),
       grpc.StatusCode.INTERNAL, "non-finite")
# With the sun's own horizon (the default) it is refused the same way or every value is finite.
try:
    tile = stub.GetLightmap(pb.GetLightmapRequest(terrain="overflow", tile=pb.TileId(x=0, y=0),
                                                  lighting=sun), timeout=60)
    values = struct.unpack(f"<{len(tile.data) // 2}e", tile.data)  # RGB half floats
    assert values and all(math.isfinite(v) for v in values), "+-3e38 checkerboard: an OK tile of NaN"
    print(f"+-3e38 checkerboard, own sun horizon: OK, {len(values)} finite values")
except grpc.RpcError as e:
    expect("+-3e38 checkerboard, own sun horizon", (e.code(), e.details() or ""),
           grpc.StatusCode.INTERNAL, "non-finite")

PY

# Every line of the log from the first request on parses as JSON; one line per request; the
# names are there as sent (the huge one cut, with its length).
/usr/bin/python3 - "$out/server.log" <<'PY'
import json, sys
raw = open(sys.argv[1], "rb").read().decode("utf-8")
lines = [l for l in raw.split("\n") if l.startswith("{")]
records = [json.loads(l) for l in lines]  # raises on a line that does not parse
other = [l for l in raw.split("\n") if l and not l.startswith("{") and not l.startswith("terralux-server")]
assert not other, f"lines that are neither JSON nor the server's own: {other[:3]}"
forged = 'x","code":0,"seconds":0}\n{"rpc":"DeformTerrain","terrain":"demo","tiles":1,"code":0}'
terrains = [r["terrain"] for r in records]
assert forged in terrains, "the forged name must be logged intact, escaped"
assert "before\0after" in terrains and "\u00e9t\u00e9\u2603" in terrains
assert not any(r["rpc"] == "DeformTerrain" and r["code"] == 0 for r in records), "a forged success line"
unparseable = [r for r in records if r.get("detail") == "unparseable request"]
assert len(unparseable) == 6 and all(r["code"] == 3 for r in unparseable), unparseable
late = [r for r in records if r["rpc"] == "StreamLightmaps" and r["terrain"] == "windowed"]
assert late and late[-1]["code"] == 4, f"the passed deadline was logged as {late[-1:]}"
longest = max(len(l) for l in lines)
assert longest < 4096, f"a log line of {longest} bytes"
assert any(r["terrain"].endswith("(3900000 bytes)") for r in records)
print(f"{len(records)} log lines, all JSON; longest {longest} bytes")
PY
kill -0 $pid || { echo "FAIL: the server died"; exit 1; }
echo ok
