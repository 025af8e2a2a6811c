#!/usr/bin/env bash
# A terrain far larger than memory would allow to hold whole, served tile by tile: a
# 40000 x 40000 VRT (10 x 10 copies of a generated 4000 x 4000 GeoTIFF, 6 GB as float
# heights; its horizons at 16 directions would be 100 GB) next to the 4000 x 4000 tile
# alone, both windowed. Prints the server's peak RSS (/usr/bin/time -v) and the cold and warm
# tile latencies on each terrain, to show that a tile's cost does not grow with the terrain.
#   bench/large_terrain.sh [COPIES]     (default 10: 40000 x 40000)
# Needs a build (BUILD=build by default), /usr/bin/time and python3-grpcio.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD:-$root/build}
copies=${1:-10}
work=$(mktemp -d)
server_pid=
cleanup() { [ -n "$server_pid" ] && kill "$server_pid" 2>/dev/null; rm -rf "$work"; }
trap cleanup EXIT

"$build/server/tools/terralux-bake" dem --dem demo:4000:7 --out "$work/tile.tif" 2>/dev/null
size=$((4000 * copies))
{
  echo "<VRTDataset rasterXSize=\"$size\" rasterYSize=\"$size\">"
  echo "  <GeoTransform>0, 30, 0, 0, 0, -30</GeoTransform>"
  echo "  <VRTRasterBand dataType=\"Float32\" band=\"1\">"
  for ((j = 0; j < copies; ++j)); do
    for ((i = 0; i < copies; ++i)); do
      echo "    <SimpleSource><SourceFilename relativeToVRT=\"1\">tile.tif</SourceFilename>"
      echo "      <SourceBand>1</SourceBand>"
      echo "      <SrcRect xOff=\"0\" yOff=\"0\" xSize=\"4000\" ySize=\"4000\"/>"
      echo "      <DstRect xOff=\"$((i * 4000))\" yOff=\"$((j * 4000))\" xSize=\"4000\" ySize=\"4000\"/>"
      echo "    </SimpleSource>"
    done
  done
  echo "  </VRTRasterBand>"
  echo "</VRTDataset>"
} > "$work/big.vrt"
echo "terrains: big.vrt ${size} x ${size} ($(awk -v s=$size 'BEGIN { printf "%.1f", s * s * 4 / 2^30 }') GiB of heights), tile.tif 4000 x 4000"

port=$((20000 + RANDOM % 20000))
t0=$(date +%s.%N)
/usr/bin/time -v "$build/server/terralux-server" --listen "127.0.0.1:$port" --workers 2 \
  --cache-mb 256 --in-memory-mb 0 --terrain big="$work/big.vrt" --terrain small="$work/tile.tif" \
  2> "$work/server.log" &
server_pid=$!
PYTHONPATH="$build/client/python" /usr/bin/python3 "$root/bench/tile_latency.py" \
  --server "127.0.0.1:$port" --terrain small --terrain big --tiles 12
t1=$(date +%s.%N)
kill -TERM "$(pgrep -P "$server_pid" terralux-server || echo "$server_pid")"
wait "$server_pid" || true
server_pid=
grep "windowed\|levels" "$work/server.log" | head -4
awk -v a="$t0" -v b="$t1" 'BEGIN { printf "wall time (start-up, coarse levels, all requests): %.1f s\n", b - a }'
grep -E "Maximum resident set size" "$work/server.log" |
  awk '{ printf "server peak RSS: %.0f MiB\n", $6 / 1024 }'
