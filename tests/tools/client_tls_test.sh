#!/usr/bin/env bash
# The C++ clients (terralux, terralux-view) against the server's TLS and client-certificate
# modes, with the bearer token, and failing fast where the server cannot be reached:
# - TLS: a lightmap fetched with --tls-ca; refused without it (with the hint that the port
#   speaks TLS) and with a CA that did not sign the server's certificate;
# - client certificates required: refused without --tls-cert/--tls-key, served with them;
#   a deform with --token-file accepted, without it refused and the terrain unchanged;
# - a dead port: the CLI ends within its connect deadline (2 s, and the default 10 s) + 2 s
#   with "cannot reach", and terralux-view too;
#   a TLS client on a plaintext port is told so.
#   client_tls_test.sh TERRALUX_SERVER TERRALUX TERRALUX_VIEW
set -euo pipefail
server=$1 cli=$2 view=$3
out=$(mktemp -d)
pid= port=
trap '[ -n "$pid" ] && kill $pid 2>/dev/null; rm -rf "$out"' EXIT
source "$(dirname "$0")/server_lib.sh"
stop() { kill "$pid"; wait "$pid" 2>/dev/null || true; pid=; }
fail() { echo "FAIL: $*"; exit 1; }
# expect_error NAME WANT CMD...: CMD fails within $limit_s (its connect deadline + 2 s; killed
# after 30 s) and its last line of stderr contains WANT.
limit_s=4
expect_error() {
  local name=$1 want=$2 t0 rc=0
  shift 2
  t0=$(date +%s%N)
  port=$port timeout 30 bash -c '"$@"' _ "$@" > "$out/$name.out" 2> "$out/$name.err" || rc=$?
  local ms=$((($(date +%s%N) - t0) / 1000000)) last
  last=$(tail -n 1 "$out/$name.err")
  [ "$rc" -ne 0 ] || fail "$name: exit code 0"
  [ "$ms" -le $((limit_s * 1000)) ] || fail "$name: took $ms ms, more than $limit_s s"
  [[ "$last" == *"$want"* ]] || fail "$name: last line '$last' lacks '$want'"
  echo "$name: rc $rc in $ms ms: $last"
}
lightmap() {  # lightmap DIR [OPTIONS...]: tile (1, 1) of the demo terrain into DIR
  local dir=$1
  shift
  "$cli" --server "127.0.0.1:$port" --connect-timeout 2 "$@" lightmap --terrain demo \
    --sun 135,30 --tiles 1,1,1,1 --out "$dir"
}
export -f lightmap
export cli

# The server's certificate, self-signed for localhost and 127.0.0.1 (its own CA), a client
# certificate signed by it, and a CA that signed neither.
openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj "/CN=localhost" \
  -addext "subjectAltName=DNS:localhost,IP:127.0.0.1" -keyout "$out/key.pem" -out "$out/cert.pem" 2>/dev/null
openssl req -newkey rsa:2048 -nodes -subj "/CN=terralux-client" -keyout "$out/client.key" \
  -out "$out/client.csr" 2>/dev/null
openssl x509 -req -in "$out/client.csr" -CA "$out/cert.pem" -CAkey "$out/key.pem" -CAcreateserial \
  -days 2 -out "$out/client.pem" 2>/dev/null
openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj "/CN=localhost" \
  -addext "subjectAltName=DNS:localhost,IP:127.0.0.1" -keyout "$out/other.key" -out "$out/other.pem" 2>/dev/null
# A client certificate signed by that other CA: a certificate, but not one the server trusts.
openssl req -newkey rsa:2048 -nodes -subj "/CN=terralux-client" -keyout "$out/stranger.key" \
  -out "$out/stranger.csr" 2>/dev/null
openssl x509 -req -in "$out/stranger.csr" -CA "$out/other.pem" -CAkey "$out/other.key" \
  -CAcreateserial -days 2 -out "$out/stranger.pem" 2>/dev/null
echo "s3cret-token-0123456789" > "$out/token"

# A dead port: bound by the OS, then closed, so nothing listens on it.
dead=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()')
expect_error dead_cli "cannot reach 127.0.0.1:$dead within 2 s" \
  "$cli" --server "127.0.0.1:$dead" --connect-timeout 2 info
limit_s=12 expect_error dead_default "cannot reach 127.0.0.1:$dead within 10 s" \
  "$cli" --server "127.0.0.1:$dead" info
expect_error dead_view "cannot reach 127.0.0.1:$dead within 2 s" \
  "$view" --server "127.0.0.1:$dead" --connect-timeout 2 --snapshot "$out/dead.png"

# A --tls-ca that is not PEM: one line naming the file, at once, before any connection (it
# used to be 21 lines of gRPC's, a 10 s wait, and a last line blaming plaintext).
echo "not a certificate" > "$out/not.pem"
limit_s=1 expect_error not_pem "$out/not.pem is not a PEM file with a CERTIFICATE" \
  "$cli" --server "127.0.0.1:$dead" --tls-ca "$out/not.pem" info
[ "$(wc -l < "$out/not_pem.err")" -eq 1 ] || { cat "$out/not_pem.err"; fail "not_pem: more than one line"; }
limit_s=1 expect_error not_pem_server "tls-cert: $out/not.pem is not a PEM file" \
  "$server" --listen 127.0.0.1:0 --tls-cert "$out/not.pem" --tls-key "$out/key.pem"

# An EC key as openssl ecparam writes it (its parameters' PEM block first) is a key all the same.
openssl ecparam -genkey -name prime256v1 -out "$out/ec.key" 2>/dev/null
openssl req -x509 -new -key "$out/ec.key" -days 2 -subj "/CN=localhost" \
  -addext "subjectAltName=DNS:localhost,IP:127.0.0.1" -out "$out/ec.pem" 2>/dev/null
grep -q "BEGIN EC PARAMETERS" "$out/ec.key" || fail "the EC key has no parameters block first"
start_server "$out/ec.log" --tile-size 128 --tls-cert "$out/ec.pem" --tls-key "$out/ec.key"
lightmap "$out/ec" --tls-ca "$out/ec.pem" 2> "$out/ec_cli.err" || { cat "$out/ec_cli.err"; fail "EC key: TLS lightmap"; }
echo "tls: an EC key after its parameters block serves"
stop

# TLS.
start_server "$out/tls.log" --tile-size 128 --tls-cert "$out/cert.pem" --tls-key "$out/key.pem"
lightmap "$out/tls" --tls-ca "$out/cert.pem" 2> "$out/tls_cli.err" || { cat "$out/tls_cli.err"; fail "TLS lightmap"; }
[ -s "$out/tls/tile_L0_X1_Y1.exr" ] && [ -s "$out/tls/mosaic.exr" ] || fail "TLS lightmap: no EXR"
echo "tls: lightmap fetched with --tls-ca"
expect_error tls_plaintext "is it a TLS port? use --tls-ca" lightmap "$out/plain"
[ ! -e "$out/plain/mosaic.exr" ] || fail "a plaintext client wrote a lightmap"
expect_error tls_other_ca "the TLS handshake fails" lightmap "$out/other" --tls-ca "$out/other.pem"
expect_error tls_plaintext_view "is it a TLS port? use --tls-ca" \
  "$view" --server "127.0.0.1:$port" --connect-timeout 2 --snapshot "$out/plain.png"
"$view" --server "127.0.0.1:$port" --tls-ca "$out/cert.pem" --snapshot "$out/tls.png" \
  --size 64x48 --max-tiles 4 > /dev/null 2> "$out/tls_view.err" || { cat "$out/tls_view.err"; fail "TLS view"; }
[ -s "$out/tls.png" ] || fail "TLS view: no snapshot"
echo "tls: terralux-view snapshot with --tls-ca"
stop

# Client certificates required, and the token.
start_server "$out/mtls.log" --tile-size 128 --tls-cert "$out/cert.pem" --tls-key "$out/key.pem" \
  --tls-client-ca "$out/cert.pem" --auth-token-file "$out/token"
mine=(--tls-ca "$out/cert.pem" --tls-cert "$out/client.pem" --tls-key "$out/client.key")
expect_error mtls_no_cert "the TLS handshake fails" lightmap "$out/nocert" --tls-ca "$out/cert.pem"
expect_error mtls_other_ca "the TLS handshake fails" lightmap "$out/stranger" --tls-ca "$out/cert.pem" \
  --tls-cert "$out/stranger.pem" --tls-key "$out/stranger.key"
[ ! -e "$out/stranger/mosaic.exr" ] || fail "a client certificate of another CA was served"
lightmap "$out/mtls" "${mine[@]}" 2> "$out/mtls_cli.err" || { cat "$out/mtls_cli.err"; fail "mTLS lightmap"; }
[ -s "$out/mtls/mosaic.exr" ] || fail "mTLS lightmap: no EXR"
echo "mtls: refused without a client certificate, lightmap fetched with one"
deform() { "$cli" --server "127.0.0.1:$port" --connect-timeout 2 "${mine[@]}" "$@" deform \
  --terrain demo --rect 10,10,4,4 --add 5; }
version() { "$cli" --server "127.0.0.1:$port" "${mine[@]}" info | sed -n 's/.*version \([0-9]*\),.*/\1/p'; }
v0=$(version)
rc=0
deform > /dev/null 2> "$out/deform_none.err" || rc=$?
[ "$rc" -ne 0 ] && grep -q "gRPC code 16" "$out/deform_none.err" || fail "deform without the token: rc $rc"
[ "$(version)" = "$v0" ] || fail "a refused deform changed the version"
deform --token-file "$out/token" > "$out/deform.json" || fail "deform with the token"
v1=$(version)
[ "$v1" = $((v0 + 1)) ] || fail "deform with the token: version $v0 -> $v1"
echo "token: deform refused without --token-file (UNAUTHENTICATED), applied with it (version $v0 -> $v1)"
stop

# A TLS client on a plaintext port.
start_server "$out/plain.log" --tile-size 128
expect_error plaintext_tls "the port answers plaintext gRPC, not TLS" lightmap "$out/p" --tls-ca "$out/cert.pem"
stop
echo ok
