#!/usr/bin/env bash
# The server under load, with bench/service_load as the clients:
#  1. threads and RSS of the server with 1, 50 and 200 StreamLightmaps streams held open;
#  2. another client's GetLightmap latency under 3000 unary calls from one client plus 200
#     held streams (a: started at once, deadline 120 s; b: kept in flight by starting another
#     whenever one ends, refused ones too), the server's threads, its peak RSS
#     (/usr/bin/time -v) and the tiles it computed for callers that had gone (its stop line);
#     a fresh server each;
#  3. the disk cache's size under tiny-tolerance requests with --cache-dir-mb 256.
# Two workers, as on the 2-core machine the figures in docs/service.md come from.
#   bench/service_load.sh BUILD_DIR [DEM]     (DEM default ../shared/data/dem/N46E008.tif)
set -euo pipefail
build=$1
dem=${2:-../shared/data/dem/N46E008.tif}
server=$build/server/terralux-server
load=$build/bench/service_load
[ -f "$dem" ] || { echo "no DEM at $dem"; exit 1; }
out=$(mktemp -d)
timepid=
trap '[ -n "$timepid" ] && kill "$(pgrep -P "$timepid")" 2>/dev/null; rm -rf "$out"' EXIT

# A free port. The server tells clients apart by address, so it listens dual-stack on [::]
# (every interface, for the minutes of the run): the flood comes from 127.0.0.1, the other
# client from [::1]. (localhost binds 127.0.0.1 alone here.)
port=$(python3 -c 'import socket; s=socket.socket(socket.AF_INET6); s.bind(("::", 0)); print(s.getsockname()[1])')

# start NAME ARGS...: the server under /usr/bin/time -v; sets $timepid and $spid.
start() {
  local name=$1
  shift
  /usr/bin/time -v -o "$out/$name.time" "$server" --listen "[::]:$port" --workers 2 \
    --terrain dem="$dem" --max-streams-per-client 256 "$@" 2> "$out/$name.log" &
  timepid=$!
  for _ in $(seq 300); do
    grep -q "listening on" "$out/$name.log" 2>/dev/null && break
    sleep 0.1
  done
  grep -q "listening on" "$out/$name.log" || { cat "$out/$name.log"; exit 1; }
  spid=$(pgrep -P "$timepid")
}
# stop NAME: SIGTERM, wait; prints the stop line and the peak RSS.
stop() {
  kill -TERM "$spid"
  wait "$timepid" || true
  timepid=
  grep "stopped" "$out/$1.log" || true
  echo "peak RSS (time -v): $(awk -F': ' '/Maximum resident/ { printf "%.0f MiB", $2 / 1024 }' "$out/$1.time")"
}
run() {
  echo "+ service_load $*"
  "$load" --target "127.0.0.1:$port" --server-pid "$spid" --terrain dem "$@"
}

echo "== 1. streams held open (threads, RSS); the other client on a quiet server"
start streams
run --calls 0 --other "[::1]:$port" --probes 5 > /dev/null  # the level's horizons, warm
for n in 1 50 200; do run --streams "$n" --hold 2; done
run --other "[::1]:$port" --probes 100
stop streams

echo "== 2a. another client's latency under 3000 calls started at once (deadline 120 s) + 200 streams"
start burst
run --calls 0 --other "[::1]:$port" --probes 5 > /dev/null
run --streams 200 --calls 3000 --other "[::1]:$port" --probes 100
stop burst

echo "== 2b. the same, the 3000 calls kept in flight (each ended call, refused ones too, started again)"
start storm
run --calls 0 --other "[::1]:$port" --probes 5 > /dev/null
run --streams 200 --calls 3000 --reissue --deadline 5 --other "[::1]:$port" --probes 100
stop storm

echo "== 3. disk cache under tiny-tolerance requests, --cache-dir-mb 256"
mkdir "$out/cache"
start tolerance --cache-dir "$out/cache" --cache-dir-mb 256
run --tolerance-requests 24 --tolerance 0.01 --cache-dir "$out/cache"
stop tolerance
