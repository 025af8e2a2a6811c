#!/usr/bin/env bash
# Work saved by replicas sharing horizons: horizon computations per tile (summed from the
# replicas' "horizons: N computed" lines at shutdown) when the same cold region is asked of
# every replica at once, for one server, and for three replicas with no cache, one shared
# --cache-dir, and a shared --cache-dir coordinated through redis-server (--redis).
#   bench/replica_sharing.sh [SIZE] [TILE]   (default 513 and 64: a demo terrain, 64 tiles)
# Needs a build (BUILD=build by default) and redis-server.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD:-$root/build}
size=${1:-513} tile=${2:-64}
server=$build/server/terralux-server client=$build/client/cli/terralux
out=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done; rm -rf "$out"' EXIT
source "$root/tests/tools/server_lib.sh"

"$build/server/tools/terralux-bake" dem --dem "demo:$size:7" --out "$out/t.tif" 2>/dev/null
last=$(( (size - 1) / tile - 1 ))
count=$(( (last + 1) * (last + 1) ))
rport=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
redis-server --port "$rport" --bind 127.0.0.1 --save '' --appendonly no --loglevel warning >/dev/null &
pids+=($!)
sleep 0.3

# run NAME REPLICAS [SERVER ARGS...]: a cold region asked of each replica at once.
run() {
  local name=$1 n=$2 ports=() started=()
  shift 2
  rm -rf "$out/cache"
  redis-cli -p "$rport" flushall >/dev/null
  for i in $(seq "$n"); do
    start_server "$out/$name$i.log" --tile-size "$tile" --workers 2 --in-memory-mb 0 \
      --terrain t="$out/t.tif" "$@"
    pids+=("$pid"); started+=("$pid"); ports+=("$port")
  done
  local t0 fetches=()
  t0=$(date +%s.%N)
  for p in "${ports[@]}"; do
    "$client" --server "127.0.0.1:$p" lightmap --terrain t --tiles "0,0,$last,$last" --sun 135,35 \
      --parallel 4 --out "$out/$name-$p" >/dev/null 2>&1 &
    fetches+=($!)
  done
  for f in "${fetches[@]}"; do wait "$f"; done
  local t1 total=0
  t1=$(date +%s.%N)
  for p in "${started[@]}"; do kill -TERM "$p"; wait "$p" 2>/dev/null || true; done
  for i in $(seq "$n"); do
    total=$((total + $(sed -n 's/.*horizons: \([0-9]*\) computed.*/\1/p' "$out/$name$i.log")))
  done
  awk -v name="$name" -v n="$n" -v total="$total" -v count="$count" -v a="$t0" -v b="$t1" \
    'BEGIN { printf "%-34s %d replicas: %4d computations for %d tiles = %.2f per tile, %.1f s\n",
             name, n, total, count, total / count, b - a }'
}

echo "demo:$size, tiles of $tile, windowed: $count tiles, each asked of every replica at once"
run "one server, --cache-dir" 1 --cache-dir "$out/cache"
run "three, no cache" 3
run "three, one --cache-dir" 3 --cache-dir "$out/cache"
run "three, one --cache-dir, --redis" 3 --cache-dir "$out/cache" --redis "127.0.0.1:$rport"
