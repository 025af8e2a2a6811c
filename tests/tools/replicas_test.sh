#!/usr/bin/env bash
# Three terralux-server replicas on loopback ports and the client with round_robin over them:
# a region of 256 tiles (64 at TILE_SIZE 64) is served by all three (counted from each
# tile's replica name), every tile exactly once, identical to one server's output. Then one
# replica is killed in the middle of a fetch: the fetch still completes, every tile once,
# identical output.
#   replicas_test.sh TERRALUX_SERVER TERRALUX_CLIENT [TILE_SIZE]
# TILE_SIZE 32 (256 tiles of the 512 x 512 demo terrain); the sanitizer build asks 64 (64
# tiles: the same paths, with less of ASan's slowed compute).
set -euo pipefail
server=$1 client=$2 tile=${3:-32}
count=$(((512 / tile) * (512 / tile)))
out=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$out"' EXIT
source "$(dirname "$0")/server_lib.sh"
start() {  # name -> sets $port, adds the pid to $pids
  start_server "$out/$1.log" --tile-size "$tile" --workers 1 --replica-name "$1"
  pids+=("$pid")
}
start r1; p1=$port; pid1=${pids[0]}
start r2; p2=$port; pid2=${pids[1]}
start r3; p3=$port
all="ipv4:127.0.0.1:$p1,127.0.0.1:$p2,127.0.0.1:$p3"
fetch() {  # target dir -> JSON stats on stdout
  "$client" --server "$1" lightmap --terrain demo --sun 135,35 --parallel 6 --out "$out/$2" 2>/dev/null
}
tiles() { echo "$1" | sed 's/.*"tiles": \([0-9]*\).*/\1/'; }

# One server alone: the reference output.
single=$(fetch "127.0.0.1:$p3" single)
echo "one replica:    $single"
[ "$(tiles "$single")" = "$count" ] || { echo "FAIL: expected $count tiles"; exit 1; }

# All three: every replica serves some, each tile once, the same mosaic.
spread=$(fetch "$all" spread)
echo "three replicas: $spread"
[ "$(tiles "$spread")" = "$count" ] || { echo "FAIL: expected $count tiles once each"; exit 1; }
for r in r1 r2 r3; do
  n=$(echo "$spread" | sed -n "s/.*\"$r\": \([0-9]*\).*/\1/p")
  [ -n "$n" ] && [ "$n" -gt 0 ] || { echo "FAIL: replica $r served no tile"; exit 1; }
done
cmp "$out/single/mosaic.exr" "$out/spread/mosaic.exr" || { echo "FAIL: mosaics differ"; exit 1; }
[ "$(ls "$out/spread" | grep -c '^tile_')" = "$count" ] || { echo "FAIL: tile files"; exit 1; }

# Kill r2 in the middle of a cold fetch (new lighting: nothing cached on r1, r3 either), once
# the client has written some tiles (it writes each as it arrives).
received() { ls "$out/killed" 2>/dev/null | grep -c '^tile_' || true; }
t0=$(date +%s.%N)
"$client" --server "$all" lightmap --terrain demo --sun 200,20 --parallel 6 --out "$out/killed" \
  > "$out/killed.json" 2>/dev/null &
fetcher=$!
for _ in $(seq 1200); do [ "$(received)" -ge $((count / 16 > 8 ? count / 16 : 8)) ] && break; sleep 0.05; done
{ kill -9 "$pid2"; wait "$pid2"; } 2>/dev/null || true
at_kill=$(received)  # counted once r2 is gone: at least what the client had when it died
wait "$fetcher" || { echo "FAIL: the fetch did not survive a replica's death"; exit 1; }
t1=$(date +%s.%N)
killed=$(cat "$out/killed.json")
echo "r2 killed:      $killed"
[ "$(tiles "$killed")" = "$count" ] || { echo "FAIL: expected $count tiles once each"; exit 1; }
# Mid-fetch: r2 had served tiles before it died (it serves none after), and the fetch had not
# finished, so the tiles still missing then came from r1 and r3.
victim=$(echo "$killed" | sed -n 's/.*"r2": \([0-9]*\).*/\1/p')
[ -n "$victim" ] && [ "$victim" -gt 0 ] || { echo "FAIL: r2 served no tile before it died"; exit 1; }
[ "$at_kill" -lt "$count" ] || { echo "FAIL: the fetch had finished before r2 died"; exit 1; }
echo "r2 served $victim tiles and died with $at_kill of $count received; r1 and r3 served the rest"
"$client" --server "127.0.0.1:$p1" lightmap --terrain demo --sun 200,20 --out "$out/ref2" 2>/dev/null
cmp "$out/ref2/mosaic.exr" "$out/killed/mosaic.exr" || { echo "FAIL: mosaic after the kill differs"; exit 1; }
awk -v a="$t0" -v b="$t1" 'BEGIN { printf "fetch with a replica killed: %.2f s\n", b - a }'
echo ok
