#!/usr/bin/env bash
# Connections are a resource the server keeps below its descriptor limit. Under
# `prlimit --nofile=256`, 300 silent TCP connections (more than the limit) are held, then let
# go: the server must answer a gRPC call within seconds of their leaving (it used to stop
# accepting for good after one accept4 failed with EMFILE), and silent connections it kept
# must be closed by the server itself after --idle-timeout.
#   descriptors_test.sh TERRALUX_SERVER PYTHONPATH
set -euo pipefail
server=$1 pythonpath=$2
out=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill -9 $pid 2>/dev/null; rm -rf "$out"' EXIT
# prlimit execs the server: $pid is the server's.
printf '#!/bin/sh\nexec prlimit --nofile=256 "%s" "$@"\n' "$server" > "$out/limited"
chmod +x "$out/limited"
server=$out/limited
source "$(dirname "$0")/server_lib.sh"
start_server "$out/server.log" --idle-timeout 2 --tile-size 64

PYTHONPATH="$pythonpath" /usr/bin/python3 - "$port" <<'PY'
import socket, sys, time
import grpc
from terralux.v1 import terralux_pb2 as pb, terralux_pb2_grpc as rpc

port = int(sys.argv[1])

def answers(deadline_s):
    """A fresh channel's ListTerrains within deadline_s: True, or the last status."""
    # A channel of its own (no subchannel shared with an earlier, refused one), waiting for
    # the connection rather than failing at the first refusal.
    channel = grpc.insecure_channel(f"127.0.0.1:{port}",
                                    options=[("grpc.use_local_subchannel_pool", 1)])
    try:
        rpc.TerraluxStub(channel).ListTerrains(pb.ListTerrainsRequest(), timeout=deadline_s,
                                               wait_for_ready=True)
        return True
    except grpc.RpcError as e:
        return e.code()
    finally:
        channel.close()

assert answers(5) is True, "the server does not answer before the flood"

# More silent connections than the process has descriptors.
held = []
for _ in range(300):
    try:
        held.append(socket.create_connection(("127.0.0.1", port), timeout=2))
    except OSError:
        break
print(f"holding {len(held)} silent connections")
time.sleep(1)
for s in held:
    s.close()

# Accepting again within seconds: a few tries of 2 s each.
got = None
for attempt in range(4):
    got = answers(2)
    if got is True:
        print(f"answered on try {attempt + 1} after the holders left")
        break
assert got is True, f"the server no longer accepts after the descriptors came back: {got}"

# A silent connection under the cap is closed by the server after --idle-timeout (2 s).
quiet = [socket.create_connection(("127.0.0.1", port), timeout=2) for _ in range(20)]
closed = 0
t0 = time.time()
for s in quiet:
    # The server's HTTP/2 settings come first; then, silent past the timeout, the end.
    try:
        while True:
            s.settimeout(max(0.1, 10 - (time.time() - t0)))
            if s.recv(4096) == b"":
                closed += 1
                break
    except OSError:
        pass
print(f"{closed} of {len(quiet)} silent connections closed by the server")
assert closed == len(quiet), f"only {closed} of {len(quiet)} silent connections were closed"
PY
grep -q "refused .* connection" "$out/server.log" || {
  cat "$out/server.log"; echo "FAIL: no log line for the refused connections"; exit 1; }
kill -0 "$pid" || { echo "FAIL: the server died"; exit 1; }
echo ok
