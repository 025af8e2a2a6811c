#!/usr/bin/env bash
# Replicas share work through Redis. Three replicas over one --cache-dir and
# one redis-server of the test's own; the same 64 cold tiles are fetched from all three at
# once. Each tile's horizons are computed once in all (summed from the replicas' stats lines),
# every replica delivers every tile, each equal to a single server's. Then a replica
# is killed while it holds leases: the others compute its tiles once its leases expire, and
# every tile is delivered.
#   replicas_redis_test.sh TERRALUX_SERVER TERRALUX_CLIENT TERRALUX_BAKE
set -euo pipefail
server=$1 client=$2 bake=$3
source "$(dirname "$0")/../ci_lib.sh"
command -v redis-server >/dev/null && command -v redis-cli >/dev/null || missing "redis-server or redis-cli"
out=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done; rm -rf "$out"' EXIT
source "$(dirname "$0")/server_lib.sh"

# A windowed terrain of 8 x 8 tiles: each level-0 tile has horizons of its own (its near
# window and the far field), so the 64 tiles are 64 distinct horizon computations. (In
# memory, one whole-level sweep would serve them all.)
"$bake" dem --dem demo:257:7 --out "$out/t.tif" 2>/dev/null
tiles=(--terrain t --tiles 0,0,7,7 --sun 135,35)
# Small tiles, few directions and a narrow apron: seconds under the sanitizers too.
serve=(--tile-size 32 --directions 8 --apron 24 --workers 2 --in-memory-mb 0 --terrain t="$out/t.tif")

rport=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
redis-server --port "$rport" --bind 127.0.0.1 --save '' --appendonly no --loglevel warning \
  > "$out/redis.log" 2>&1 &
pids+=($!)
rcli() { redis-cli -p "$rport" "$@"; }
for _ in $(seq 100); do [ "$(rcli ping 2>/dev/null)" = PONG ] && break; sleep 0.05; done
[ "$(rcli ping)" = PONG ] || { cat "$out/redis.log"; echo "FAIL: redis-server did not start"; exit 1; }

start() {  # name cache-dir [args...] -> sets $port and $pid, adds the pid to $pids
  local name=$1 cache=$2
  shift 2
  start_server "$out/$name.log" "${serve[@]}" --replica-name "$name" --cache-dir "$cache" \
    --redis "127.0.0.1:$rport" --redis-lease-ms 3000 "$@"
  pids+=("$pid")
}
fetch() {  # port dir -> the client's JSON on stdout
  "$client" --server "127.0.0.1:$1" lightmap "${tiles[@]}" --parallel 4 --out "$out/$2" 2>/dev/null
}
delivered() { sed 's/.*"tiles": \([0-9]*\).*/\1/' "$1"; }
# Tile by tile: the mosaic of a windowed terrain takes a shared edge sample from whichever
# neighbour arrived last (they differ in the last bits), so it is not compared.
same_tiles() {  # dir -> fails unless its 64 tiles equal the single server's
  [ "$(ls "$out/$1" | grep -c '^tile_')" = 64 ] || { echo "FAIL: $1: tile files"; exit 1; }
  for t in "$out"/single/tile_*; do
    cmp -s "$t" "$out/$1/${t##*/}" || { echo "FAIL: $1/${t##*/} differs from one server's"; exit 1; }
  done
}
stop() { for p in "$@"; do kill -TERM "$p"; wait "$p" 2>/dev/null || true; done; }
# A count from the line a stopped replica's log ends with: "horizons: N computed, ...".
computed() { sed -n 's/.*horizons: \([0-9]*\) computed.*/\1/p' "$out/$1.log"; }
field() { sed -n "s/.*horizons: .* \([0-9]*\) $2.*/\1/p" "$out/$1.log"; }

# The reference: one server of its own, no cache, no Redis.
"$server" --help >/dev/null
start_server "$out/single.log" "${serve[@]}"
pids+=("$pid")
fetch "$port" single > "$out/single.json"
stop "$pid"
[ "$(delivered "$out/single.json")" = 64 ] || { echo "FAIL: the single server gave $(cat "$out/single.json")"; exit 1; }

# Three replicas, the same 64 cold tiles asked of each at once.
start r1 "$out/cache"; p1=$port r1=$pid
start r2 "$out/cache"; p2=$port r2=$pid
start r3 "$out/cache"; p3=$port r3=$pid
grep -q "sharing work through redis" "$out/r1.log" || { cat "$out/r1.log"; echo "FAIL: r1 did not reach redis"; exit 1; }
fetch "$p1" f1 > "$out/f1.json" & c1=$!
fetch "$p2" f2 > "$out/f2.json" & c2=$!
fetch "$p3" f3 > "$out/f3.json" & c3=$!
wait "$c1" && wait "$c2" && wait "$c3" || { echo "FAIL: a fetch failed"; exit 1; }
for f in f1 f2 f3; do
  [ "$(delivered "$out/$f.json")" = 64 ] || { echo "FAIL: $f: $(cat "$out/$f.json")"; exit 1; }
  same_tiles "$f"
done
stop "$r1" "$r2" "$r3"
n1=$(computed r1) n2=$(computed r2) n3=$(computed r3)
total=$((n1 + n2 + n3))
grep -h "horizons:" "$out"/r[123].log
echo "three replicas, 64 tiles asked of each at once: horizons computed $n1 + $n2 + $n3 = $total"
[ "$total" = 64 ] || { echo "FAIL: expected each of the 64 tiles' horizons computed once, got $total"; exit 1; }
for r in r1 r2 r3; do
  [ "$(field "$r" "computed unshared")" = 0 ] || { echo "FAIL: $r computed without a lease"; exit 1; }
done

# A replica killed while it holds leases: v computes the tiles alone (one worker) until it is
# caught holding a lease, and is stopped there (SIGSTOP: it neither renews nor stores from
# then on), then killed. s1 and s2 are then asked for all 64 tiles, over a cold cache.
rcli flushall > /dev/null
start s1 "$out/cache2"; q1=$port s1=$pid
start s2 "$out/cache2"; q2=$port s2=$pid
# v's leases outlive it by 4 to 6 s (the holder sets the expiry, renewed every 2 s): time
# for s1 and s2, slowed by a sanitizer, to find them held rather than expired already.
start v "$out/cache2" --workers 1 --redis-lease-ms 6000; v=$pid
# The client itself in the background (not a function's subshell): its pid is killed below.
"$client" --server "127.0.0.1:$port" lightmap "${tiles[@]}" --parallel 4 --out "$out/fv" \
  > /dev/null 2>&1 &
cv=$!
pids+=("$cv")
# v's leases on tiles not stored yet (one whose file is in place is only being released).
computing() {
  for k in $(rcli --scan --pattern 'terralux:lease:*'); do
    case $(rcli get "$k") in v:*) [ -f "$out/cache2/${k#terralux:lease:}.horizons" ] || echo "$k" ;; esac
  done | grep -c . || true
}
held=
for _ in $(seq 400); do
  if [ -n "$(rcli --scan --pattern 'terralux:lease:*' | head -1)" ]; then
    kill -STOP "$v"
    held=$(computing)
    [ "$held" -gt 0 ] && break
    kill -CONT "$v"  # caught between two tiles, or storing one: go on
  fi
  sleep 0.01
done
[ -n "$held" ] && [ "$held" -gt 0 ] || { echo "FAIL: v was never caught holding a lease"; exit 1; }
stored=$(ls "$out/cache2" | grep -c '\.horizons$' || true)
kill -9 "$v"; wait "$v" 2>/dev/null || true
kill "$cv" 2>/dev/null || true; wait "$cv" 2>/dev/null || true
echo "v killed holding $held leases on tiles it had not stored, with $stored tiles' horizons stored"
[ "$stored" -lt 64 ] || { echo "FAIL: v had finished before it was killed"; exit 1; }
fetch "$q1" g1 > "$out/g1.json" & c1=$!
fetch "$q2" g2 > "$out/g2.json" & c2=$!
wait "$c1" && wait "$c2" || { echo "FAIL: a fetch failed after v died"; exit 1; }
for f in g1 g2; do
  [ "$(delivered "$out/$f.json")" = 64 ] || { echo "FAIL: $f: $(cat "$out/$f.json")"; exit 1; }
  same_tiles "$f"
done
stop "$s1" "$s2"
m1=$(computed s1) m2=$(computed s2)
grep -h "horizons:" "$out"/s[12].log
over=$(( $(field s1 "leases taken over") + $(field s2 "leases taken over") ))
echo "after v's death: s1 and s2 computed $m1 + $m2 = $((m1 + m2)) of the $((64 - stored)) left, $over of them after v's lease expired"
[ $((m1 + m2)) = $((64 - stored)) ] || { echo "FAIL: expected the $((64 - stored)) tiles v had not stored computed once"; exit 1; }
[ "$over" -ge 1 ] || { echo "FAIL: no lease of v's was taken over after it expired"; exit 1; }
echo ok
