#!/usr/bin/env bash
# A server killed while a client waits on it: terralux-view --snapshot and the terralux CLI
# end within their --timeout (5 s here) and say that the server stopped answering (the view
# used to wait 120 s past --timeout 30, and 361 s by default; the CLI 600 s).
#   server_gone_test.sh TERRALUX_SERVER TERRALUX_CLIENT TERRALUX_VIEW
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
echo ok
