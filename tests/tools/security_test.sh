#!/usr/bin/env bash
# Security of terralux-server: the mutating ClearCache needs the bearer token (without it, or
# with a wrong one, UNAUTHENTICATED and the cache is untouched); with TLS on, a plaintext
# client is refused and a client trusting the certificate is served; with client
# certificates required, a TLS client without one is refused.
#   security_test.sh TERRALUX_SERVER PYTHONPATH
set -euo pipefail
server=$1 pythonpath=$2
out=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill $pid 2>/dev/null; rm -rf "$out"' EXIT
source "$(dirname "$0")/server_lib.sh"
start() { start_server "$out/server.log" --tile-size 128 "$@"; }
stop() { kill "$pid"; wait "$pid" 2>/dev/null || true; pid=; }

# A token of 15 characters is refused at start-up (16 at least), one of 16 is taken; the line's
# newline and spaces around it are not part of it.
printf 'abcdefghijklmno\n' > "$out/short"
printf '  abcdefghijklmnop  \n' > "$out/sixteen"
rc=0
"$server" --listen 127.0.0.1:0 --auth-token-file "$out/short" 2> "$out/short.log" || rc=$?
[ "$rc" -eq 1 ] && grep -q "at least 16 characters" "$out/short.log" ||
  { cat "$out/short.log"; echo "FAIL: a 15-character token was taken (rc $rc)"; exit 1; }
start --auth-token-file "$out/sixteen"
PYTHONPATH="$pythonpath" /usr/bin/python3 - "$port" <<'PY'
import sys
import grpc
from terralux.v1 import terralux_pb2 as pb, terralux_pb2_grpc as rpc
stub = rpc.TerraluxStub(grpc.insecure_channel(f"127.0.0.1:{sys.argv[1]}"))
stub.ClearCache(pb.ClearCacheRequest(), metadata=[("authorization", "Bearer abcdefghijklmnop")], timeout=10)
for near in ["Bearer   abcdefghijklmnop  ", "Bearer abcdefghijklmno"]:
    try:
        stub.ClearCache(pb.ClearCacheRequest(), metadata=[("authorization", near)], timeout=10)
        raise AssertionError(f"{near!r} was taken")
    except grpc.RpcError as e:
        assert e.code() == grpc.StatusCode.UNAUTHENTICATED, e.code()
print("token file: 15 characters refused at start-up, 16 taken without the spaces around them")
PY
stop

echo "s3cret-token-0123456789" > "$out/token"
start --auth-token-file "$out/token"
PYTHONPATH="$pythonpath" /usr/bin/python3 - "$port" <<'PY'
import sys
import grpc
from terralux.v1 import terralux_pb2 as pb, terralux_pb2_grpc as rpc
stub = rpc.TerraluxStub(grpc.insecure_channel(f"127.0.0.1:{sys.argv[1]}"))
sun = pb.LightingParameters(sun=pb.SunDirection(azimuth_deg=135, elevation_deg=30))
tile = lambda: stub.GetLightmap(pb.GetLightmapRequest(terrain="demo", tile=pb.TileId(level=0, x=1, y=1), lighting=sun), timeout=60)
tile()
assert tile().stats.horizon_cache_hit, "the second call must hit the cache"
for metadata in ([], [("authorization", "Bearer wrong-token-0123456789")], [("authorization", "s3cret-token-0123456789")]):
    try:
        stub.ClearCache(pb.ClearCacheRequest(), metadata=metadata, timeout=10)
        raise AssertionError(f"ClearCache with {metadata} must be refused")
    except grpc.RpcError as e:
        assert e.code() == grpc.StatusCode.UNAUTHENTICATED, e.code()
assert tile().stats.horizon_cache_hit, "a refused ClearCache must change nothing"
r = stub.ClearCache(pb.ClearCacheRequest(), metadata=[("authorization", "Bearer s3cret-token-0123456789")], timeout=10)
assert r.entries_dropped >= 1, r
assert not tile().stats.horizon_cache_hit, "after ClearCache the horizons are recomputed"
print(f"token: refused without it, wrong or unprefixed; accepted with it ({r.entries_dropped} entries dropped)")
PY
stop

# A self-signed certificate for localhost (its own CA), and TLS on.
openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj "/CN=localhost" \
  -addext "subjectAltName=DNS:localhost,IP:127.0.0.1" -keyout "$out/key.pem" -out "$out/cert.pem" 2>/dev/null
for mode in tls mtls; do
  extra=()
  [ "$mode" = mtls ] && extra=(--tls-client-ca "$out/cert.pem")
  start --tls-cert "$out/cert.pem" --tls-key "$out/key.pem" "${extra[@]}"
  PYTHONPATH="$pythonpath" /usr/bin/python3 - "$port" "$out" "$mode" <<'PY'
import sys
import grpc
from terralux.v1 import terralux_pb2 as pb, terralux_pb2_grpc as rpc
port, out, mode = sys.argv[1], sys.argv[2], sys.argv[3]
def terrains(channel):
    return [t.name for t in rpc.TerraluxStub(channel).ListTerrains(pb.ListTerrainsRequest(), timeout=5).terrains]
try:
    terrains(grpc.insecure_channel(f"127.0.0.1:{port}"))
    raise AssertionError("a plaintext client must be refused")
except grpc.RpcError as e:
    assert e.code() == grpc.StatusCode.UNAVAILABLE, e.code()
ca = open(f"{out}/cert.pem", "rb").read()
server_only = grpc.ssl_channel_credentials(root_certificates=ca)
if mode == "tls":
    assert terrains(grpc.secure_channel(f"localhost:{port}", server_only)) == ["demo"]
    print("tls: plaintext refused, TLS client served")
else:
    try:
        terrains(grpc.secure_channel(f"localhost:{port}", server_only))
        raise AssertionError("a TLS client without a certificate must be refused")
    except grpc.RpcError as e:
        assert e.code() == grpc.StatusCode.UNAVAILABLE, e.code()
    mutual = grpc.ssl_channel_credentials(root_certificates=ca, private_key=open(f"{out}/key.pem", "rb").read(),
                                          certificate_chain=ca)
    assert terrains(grpc.secure_channel(f"localhost:{port}", mutual)) == ["demo"]
    print("mtls: plaintext and certificate-less TLS refused, client certificate served")
PY
  stop
done
echo ok
