#!/usr/bin/env bash
# SIGTERM while a stream is in flight (docs/service.md, "Shutdown"): the stream goes on for the
# grace of 8 s, tiles still arriving, then ends with UNAVAILABLE (or completes, if it can
# within the grace); a new stream is refused; the server exits 0, saying it stopped.
#   shutdown_test.sh TERRALUX_SERVER PYTHONPATH
set -euo pipefail
server=$1 pythonpath=$2
out=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill -9 $pid 2>/dev/null; rm -rf "$out"' EXIT
source "$(dirname "$0")/server_lib.sh"
start_server "$out/server.log" --workers 2
PYTHONPATH="$pythonpath" /usr/bin/python3 - "$port" "$pid" <<'PY'
import os, signal, sys, time
import grpc
from terralux.v1 import terralux_pb2 as pb, terralux_pb2_grpc as rpc

port, server = sys.argv[1], int(sys.argv[2])
stub = rpc.TerraluxStub(grpc.insecure_channel(f"127.0.0.1:{port}"))
# The demo's 2 x 2 tiles over 1000 steps of the sun's azimuth: 4004 tiles, far more than 8 s
# of work on 2 workers.
request = pb.StreamLightmapsRequest(
    terrain="demo", x0=0, y0=0, x1=1, y1=1, steps=1000, azimuth_end_deg=300,
    lighting=pb.LightingParameters(sun=pb.SunDirection(azimuth_deg=60, elevation_deg=30)))
total = after = 0
code, signalled = grpc.StatusCode.OK, None
try:
    for _ in stub.StreamLightmaps(request, timeout=120):
        total += 1
        if signalled is not None:
            after += 1
        elif total == 10:
            os.kill(server, signal.SIGTERM)
            signalled = time.monotonic()
except grpc.RpcError as e:
    code = e.code()
took = time.monotonic() - signalled
print(f"{total} tiles, {after} after SIGTERM over {took:.1f} s, then {code}")
assert after >= 20, f"the stream was cut at once ({after} tiles after the signal), not given its grace"
assert (code == grpc.StatusCode.UNAVAILABLE and total < 4004) or (code == grpc.StatusCode.OK and total == 4004), code
try:
    next(iter(stub.StreamLightmaps(request, timeout=10)))
    raise AssertionError("a new stream was served during shutdown")
except grpc.RpcError as e:
    assert e.code() == grpc.StatusCode.UNAVAILABLE, e.code()
PY
rc=0
wait "$pid" || rc=$?
pid=
[ "$rc" -eq 0 ] || { tail -5 "$out/server.log"; echo "FAIL: the server exited $rc after SIGTERM"; exit 1; }
grep -q "signal 15, shutting down" "$out/server.log" && grep -q "terralux-server: stopped" "$out/server.log" ||
  { tail -5 "$out/server.log"; echo "FAIL: no shutdown lines"; exit 1; }
echo ok
