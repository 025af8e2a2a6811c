#!/usr/bin/env bash
# A remote terrain whose store hangs (it sends the headers of a response, then nothing) beside
# a local one: the local terrain is served within seconds, the remote one is told to be
# loading, then left out once GDAL's read times out; SIGTERM ends the server while such a
# load still hangs.
#   hung_store_test.sh TERRALUX_SERVER TERRALUX_BAKE PYTHONPATH
set -euo pipefail
server=$1 bake=$2 pythonpath=$3
out=$(mktemp -d)
pid= store=
trap '[ -n "$pid" ] && kill -9 $pid 2>/dev/null; [ -n "$store" ] && kill $store 2>/dev/null; rm -rf "$out"' EXIT
"$bake" dem --dem demo:200 --out "$out/local.tif" 2>/dev/null

# The store: every request gets a 200 with a length, then silence.
/usr/bin/python3 - "$out/store.port" <<'PY' &
import os, socket, sys, threading, time
s = socket.socket()
s.bind(("127.0.0.1", 0))
s.listen(64)
with open(sys.argv[1] + ".tmp", "w") as f:
    f.write(str(s.getsockname()[1]))
os.replace(sys.argv[1] + ".tmp", sys.argv[1])
def hang(c):
    c.recv(65536)
    c.sendall(b"HTTP/1.1 200 OK\r\nContent-Length: 100000000\r\nAccept-Ranges: bytes\r\n\r\n")
    time.sleep(3600)
while True:
    c, _ = s.accept()
    threading.Thread(target=hang, args=(c,), daemon=True).start()
PY
store=$!
for _ in $(seq 100); do [ -s "$out/store.port" ] && break; sleep 0.1; done
url="/vsicurl/http://127.0.0.1:$(cat "$out/store.port")/dem.tif"

source "$(dirname "$0")/server_lib.sh"
# GDAL's stall timeout at 6 s (the server's own default is 10) to keep the test short, and
# well past the 2 s after which the server serves without it.
export GDAL_HTTP_LOW_SPEED_TIME=6
t0=$(date +%s%N)
START_TENTHS=80 start_server "$out/server.log" --tile-size 64 --terrain "hung=$url" \
  --terrain "local=$out/local.tif"
echo "listening after $(( ($(date +%s%N) - t0) / 1000000 )) ms"

PYTHONPATH="$pythonpath" /usr/bin/python3 - "$port" "$out/server.log" <<'PY'
import sys, time
import grpc
from terralux.v1 import terralux_pb2 as pb, terralux_pb2_grpc as rpc
port, log = sys.argv[1], sys.argv[2]
stub = rpc.TerraluxStub(grpc.insecure_channel(f"127.0.0.1:{port}"))
sun = pb.LightingParameters(sun=pb.SunDirection(azimuth_deg=135, elevation_deg=30))
names = [t.name for t in stub.ListTerrains(pb.ListTerrainsRequest(), timeout=10).terrains]
assert names == ["local"], f"served: {names}"
stub.GetLightmap(pb.GetLightmapRequest(terrain="local", lighting=sun), timeout=30)
print("local: a lightmap while the store hangs")
def code(terrain):
    try:
        stub.GetLightmap(pb.GetLightmapRequest(terrain=terrain, lighting=sun), timeout=10)
        return grpc.StatusCode.OK, ""
    except grpc.RpcError as e:
        return e.code(), e.details()
c, msg = code("hung")
assert c == grpc.StatusCode.UNAVAILABLE and "still loading" in msg, (c, msg)
print(f"hung while loading: {c.name} {msg!r}")
for _ in range(300):
    if "hung=" in open(log).read() and "left out" in open(log).read():
        break
    time.sleep(0.1)
else:
    raise AssertionError("the hung terrain was never left out")
c, msg = code("hung")
assert c == grpc.StatusCode.NOT_FOUND, (c, msg)
print(f"hung once left out: {c.name}")
PY
grep "left out" "$out/server.log"

# SIGTERM with a load still hanging: a second server whose store never ends the read.
export GDAL_HTTP_LOW_SPEED_TIME=600
kill "$pid"; wait "$pid" || true
START_TENTHS=80 start_server "$out/server2.log" --tile-size 64 --terrain "hung=$url" \
  --terrain "local=$out/local.tif"
kill -TERM "$pid"
for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$pid" 2>/dev/null; then
  cat "$out/server2.log"; echo "FAIL: SIGTERM did not end a server with a hung load"; exit 1
fi
pid=
grep -q "had not ended" "$out/server2.log" || { cat "$out/server2.log"; echo "FAIL: no word of the hung load"; exit 1; }
echo ok
