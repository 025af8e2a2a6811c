#!/usr/bin/env bash
# SIGTERM and SIGINT while terralux-server is still loading its terrains: a sparse
# 200000 x 200000 GeoTIFF (7 MB on disk) takes minutes to read its coarse levels, and the
# signals used to be ignored until serving began. Each must end the server within 2 s.
#   startup_signal_test.sh TERRALUX_SERVER
set -euo pipefail
server=$1
out=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill -9 $pid 2>/dev/null; rm -rf "$out"' EXIT
gdal_create -q -outsize 200000 200000 -ot Float32 -co TILED=YES -co SPARSE_OK=TRUE \
  -co COMPRESS=DEFLATE -co BIGTIFF=YES "$out/sparse.tif"
for sig in TERM INT; do
  "$server" --listen 127.0.0.1:0 --in-memory-mb 0 --terrain big="$out/sparse.tif" 2> "$out/$sig.log" &
  pid=$!
  for _ in $(seq 100); do
    grep -q "reading its coarse levels" "$out/$sig.log" && break
    sleep 0.1
  done
  grep -q "reading its coarse levels" "$out/$sig.log" || { cat "$out/$sig.log"; echo "FAIL: no start"; exit 1; }
  sleep 0.5  # well into the read
  kill -$sig $pid
  for _ in $(seq 20); do
    kill -0 $pid 2>/dev/null || break
    sleep 0.1
  done
  if kill -0 $pid 2>/dev/null; then
    cat "$out/$sig.log"; echo "FAIL: SIG$sig during start-up ignored for 2 s"; exit 1
  fi
  wait $pid || true
  pid=
  grep -q "during start-up, exiting" "$out/$sig.log" || { cat "$out/$sig.log"; echo "FAIL: no message"; exit 1; }
  echo "SIG$sig during start-up: exited within 2 s"
done
echo ok
