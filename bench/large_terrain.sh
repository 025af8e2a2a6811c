#!/usr/bin/env bash
# Terrains far larger than memory would allow to hold whole, served tile by tile: a 4000 x
# 4000 GeoTIFF (generated), a 40000 x 40000 VRT of 10 x 10 copies of it (6 GB as float
# heights; its horizons at 16 directions would be 100 GB) and, with PLANET=1, the globe at one
# arc-second (1296000 x 648000, 3.4 TB as heights) as nested VRTs of one real DEM repeated
# (a few hundred KB of XML, no new data). One server per terrain, windowed; for each: the
# time from start to serving (the "listening" line), the first level-0 tile's latency, cold
# and warm tile latencies, and the server's peak RSS (/usr/bin/time -v).
#   bench/large_terrain.sh [COPIES]     (default 10: 40000 x 40000)
#   SERVER_ARGS="--whole-read-mb 1000000" bench/large_terrain.sh   (every sample read first,
#                                                                  before serving)
# Needs a build (BUILD=build by default), /usr/bin/time and python3-grpcio.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD:-$root/build}
copies=${1:-10}
dem=${DEM:-$root/../shared/data/dem/N44W072.hgt}
work=$(mktemp -d)
server_pid=
cleanup() { [ -n "$server_pid" ] && kill "$server_pid" 2>/dev/null; rm -rf "$work"; }
trap cleanup EXIT

# vrt OUT SIZE_X SIZE_Y TILE SOURCE [GEOTRANSFORM SRS]: copies of SOURCE's first TILE x TILE.
vrt() {
  local out=$1 sx=$2 sy=$3 t=$4 src=$5 gt=${6:-"0, 30, 0, 0, 0, -30"} srs=${7:-}
  {
    echo "<VRTDataset rasterXSize=\"$sx\" rasterYSize=\"$sy\">"
    [ -n "$srs" ] && echo "  <SRS>$srs</SRS>"
    echo "  <GeoTransform>$gt</GeoTransform>"
    echo "  <VRTRasterBand dataType=\"Float32\" band=\"1\">"
    for ((y = 0; y < sy; y += t)); do
      for ((x = 0; x < sx; x += t)); do
        echo "    <SimpleSource><SourceFilename>$src</SourceFilename><SourceBand>1</SourceBand>"
        echo "      <SrcRect xOff=\"0\" yOff=\"0\" xSize=\"$t\" ySize=\"$t\"/><DstRect xOff=\"$x\" yOff=\"$y\" xSize=\"$t\" ySize=\"$t\"/></SimpleSource>"
      done
    done
    echo "  </VRTRasterBand>"
    echo "</VRTDataset>"
  } > "$out"
}

"$build/server/tools/terralux-bake" dem --dem demo:4000:7 --out "$work/tile.tif" 2>/dev/null
size=$((4000 * copies))
vrt "$work/big.vrt" $size $size 4000 "$work/tile.tif"
terrains=("small=$work/tile.tif" "big=$work/big.vrt")
if [ "${PLANET:-0}" = 1 ]; then
  # 1200 x 1200 of the DEM, 36 x 36 of those (43200 x 43200), 30 x 15 of those: the globe
  # at one arc-second, -180 to 180 east, 90 to -90 north.
  vrt "$work/block.vrt" 43200 43200 1200 "$dem"
  vrt "$work/planet.vrt" 1296000 648000 43200 "$work/block.vrt" \
    "-180, 0.000277777777777778, 0, 90, 0, -0.000277777777777778" EPSG:4326
  terrains+=("planet=$work/planet.vrt")
  echo "planet.vrt: $(cat "$work/block.vrt" "$work/planet.vrt" | wc -c) bytes of XML"
fi

for spec in "${terrains[@]}"; do
  name=${spec%%=*}
  port=$((20000 + RANDOM % 20000))
  t0=$(date +%s.%N)
  # shellcheck disable=SC2086
  /usr/bin/time -v "$build/server/terralux-server" --listen "127.0.0.1:$port" --workers 2 \
    --cache-mb 256 --in-memory-mb 0 ${SERVER_ARGS:-} --terrain "$spec" 2> "$work/server.log" &
  server_pid=$!
  until grep -q "listening on" "$work/server.log"; do
    kill -0 "$server_pid" 2>/dev/null || { cat "$work/server.log"; exit 1; }
    sleep 0.1
  done
  t1=$(date +%s.%N)
  grep "terrain '$name': [0-9]" "$work/server.log"
  awk -v a="$t0" -v b="$t1" -v n="$name" 'BEGIN { printf "%s: serving after %.1f s\n", n, b - a }'
  PYTHONPATH="$build/client/python" /usr/bin/python3 "$root/bench/tile_latency.py" \
    --server "127.0.0.1:$port" --terrain "$name" --tiles 12
  kill -TERM "$(pgrep -P "$server_pid" terralux-server || echo "$server_pid")"
  wait "$server_pid" || true
  server_pid=
  grep -E "Maximum resident set size" "$work/server.log" |
    awk -v n="$name" '{ printf "%s: server peak RSS %.0f MiB\n", n, $6 / 1024 }'
done
