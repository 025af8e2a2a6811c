#!/usr/bin/env bash
# The clients when what they depend on fails:
# - a server killed while a client waits on it: terralux-view --snapshot and the terralux CLI
#   end within their --timeout (5 s here) and say that the server stopped answering (the view
#   used to wait 120 s past --timeout 30, and 361 s by default; the CLI 600 s);
# - deform over replicas of which one is gone: the error says which replicas took the edit;
# - a disk that takes no more (a file-size limit): the CLI fails saying so, no .tmp left.
#   client_failures_test.sh TERRALUX_SERVER TERRALUX_CLIENT TERRALUX_VIEW
set -euo pipefail
server=$1 client=$2 view=$3
out=$(mktemp -d)
pid= waiter=
trap '[ -n "$pid" ] && kill -9 $pid 2>/dev/null; [ -n "$waiter" ] && kill -9 $waiter 2>/dev/null; rm -rf "$out"' EXIT
source "$(dirname "$0")/server_lib.sh"

# until_logged LOG PATTERN: waits (5 s at most) for PATTERN in LOG.
until_logged() {
  for _ in $(seq 100); do grep -q "$2" "$1" && return 0; sleep 0.05; done
  cat "$1"; echo "FAIL: no '$2' in $1"; exit 1
}

check_gone() {  # name rc started-ms log
  local name=$1 rc=$2 ms=$3 log=$4
  echo "$name: exit $rc after $ms ms: $(tail -n 1 "$log")"
  [ "$rc" -ne 0 ] || { echo "FAIL: $name succeeded against a killed server"; exit 1; }
  [ "$ms" -lt 9000 ] || { echo "FAIL: $name took $ms ms with --timeout 5"; exit 1; }
  grep -q "stopped answering" "$log" || { cat "$log"; echo "FAIL: $name did not say the server stopped answering"; exit 1; }
}

for who in view cli; do
  # Small tiles and many directions: the work outlasts the moment the server is killed.
  start_server "$out/server-$who.log" --tile-size 32 --directions 64
  t0=$(date +%s%N)
  if [ $who = view ]; then
    "$view" --server "127.0.0.1:$port" --terrain demo --sun 135,35 --size 320x240 \
      --snapshot "$out/v.png" --timeout 5 2> "$out/$who.log" &
    waiter=$!
    until_logged "$out/server-$who.log" '"rpc":"ListTerrains"'
  else
    "$client" --server "127.0.0.1:$port" lightmap --terrain demo --sun 135,35 --out "$out/lm" \
      --timeout 5 2> "$out/$who.log" &
    waiter=$!
    until_logged "$out/server-$who.log" '"rpc":"GetTerrain"'
  fi
  kill -9 "$pid"; wait "$pid" 2>/dev/null || true; pid=
  rc=0; wait "$waiter" || rc=$?; waiter=
  check_gone "$who" "$rc" $(( ($(date +%s%N) - t0) / 1000000 )) "$out/$who.log"
done

dead=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()')
start_server "$out/server-deform.log" --tile-size 32 --allow-open-mutations
rc=0
"$client" --servers "127.0.0.1:$port,127.0.0.1:$dead" --connect-timeout 2 deform --terrain demo \
  --rect 10,10,4,4 --add 5 > "$out/deform.out" 2> "$out/deform.err" || rc=$?
echo "deform over a live and a dead replica: exit $rc: $(tail -n 1 "$out/deform.err")"
[ "$rc" -ne 0 ] || { echo "FAIL: deform succeeded with a replica gone"; exit 1; }
grep -q "already applied on 127.0.0.1:$port (now at version 2)" "$out/deform.err" ||
  { echo "FAIL: the error does not say which replica took the edit"; exit 1; }

# Tiles of 33 x 33 half-float EXR (3 to 7 KB each) under a 1500-byte file-size limit.
rc=0
prlimit --fsize=1500 "$client" --server "127.0.0.1:$port" lightmap --terrain demo --sun 135,35 \
  --tiles 0,0,1,1 --out "$out/full" 2> "$out/full.err" || rc=$?
echo "lightmap onto a disk that takes no more: exit $rc: $(tail -n 1 "$out/full.err")"
[ "$rc" -eq 1 ] && grep -q "cannot write" "$out/full.err" ||
  { cat "$out/full.err"; echo "FAIL: the failed write was not reported"; exit 1; }
if ls "$out/full" | grep -q '\.tmp$'; then ls -la "$out/full"; echo "FAIL: a .tmp file was left"; exit 1; fi
kill "$pid"; wait "$pid" 2>/dev/null || true; pid=
echo ok
