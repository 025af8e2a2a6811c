#!/usr/bin/env bash
# terralux-view's frame time, first picture and time-of-day change, the server's lightmaps
# against --gpu-relight, at --lod 0.5, 1.5 and 4 on bigtujunga (tiles of 128), 1024 x 640.
#   bench/view_relight.sh [FRAMES]     (from the repository root, after a build)
set -u
frames=${1:-3}
log=$(mktemp)
build/server/terralux-server --listen 127.0.0.1:0 --tile-size 128 \
  --terrain tuj=../shared/data/dem/bigtujunga_utm11_30m.tif 2> "$log" &
spid=$!
trap 'kill $spid 2>/dev/null; rm -f "$log"' EXIT
for _ in $(seq 300); do
  port=$(sed -n 's/.*listening on 127.0.0.1:\([0-9]*\).*/\1/p' "$log")
  [ -n "$port" ] && break
  sleep 0.1
done
for lod in 0.5 1.5 4; do
  for mode in lightmaps gpu; do
    extra=()
    [ $mode = gpu ] && extra=(--gpu-relight)
    echo "lod $lod $mode"
    build/client/render/terralux-view --server "127.0.0.1:$port" --terrain tuj --lod $lod \
      --time 2024-06-21T16:00:00Z --snapshot "/tmp/view_relight_${mode}_$lod.png" \
      --frames "$frames" --measure-relight "${extra[@]}" 2>&1 | grep -E 'arrived|"tiles"'
  done
done
