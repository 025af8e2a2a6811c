#!/usr/bin/env bash
# Terrains from object storage: a COG made from a real DEM crop, served over HTTP by a local
# server that honours Range requests (range_server.py), given to terralux-server as
# /vsicurl/http://...: the same tiles, bit for bit, as from the local file, read by range
# requests (never a whole-file GET), in memory and windowed; and the same disk cache: a
# /vsicurl/ server over the local file's --cache-dir computes nothing new.
# An I/O equivalence test (the same tiles by another path); that the tiles are right is
# proved by the engine's and the service's own tests.
#   vsicurl_test.sh TERRALUX_SERVER TERRALUX_CLIENT DEM_DIR
set -euo pipefail
server=$1 client=$2 dem=$3/N46E008.tif
source "$(dirname "$0")/../ci_lib.sh"
[ -f "$dem" ] || missing "DEM $dem"
out=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$out"' EXIT
source "$(dirname "$0")/server_lib.sh"

# A crop with voids (SRTM without void filling), as a COG in 128-sample blocks.
mkdir "$out/store"
gdal_translate -q -srcwin 0 0 1024 900 -of COG -co BLOCKSIZE=128 -co COMPRESS=DEFLATE \
  "$dem" "$out/store/crop.tif"
python3 "$(dirname "$0")/range_server.py" "$out/store" "$out/http.port" >> "$out/http.log" &
pids+=("$!")
for _ in $(seq 100); do [ -s "$out/http.port" ] && break; sleep 0.1; done
url="/vsicurl/http://127.0.0.1:$(cat "$out/http.port")/crop.tif"

fetch() {  # out-dir server-args... : serves, fetches every tile, stops the server
  local dir=$1
  shift
  start_server "$out/$dir.log" --tile-size 64 --workers 1 "$@"
  pids+=("$pid")
  served_from=$(wc -l < "$out/http.log")  # requests before this were start-up's
  "$client" --server "127.0.0.1:$port" lightmap --terrain crop --sun 135,25 --tiles 6,6,8,8 --out "$out/$dir" \
    2>/dev/null
  kill "$pid"
  wait "$pid" || true
}
compare() {  # dir-a dir-b: every tile file and the mosaic, byte for byte
  local n=0
  for f in "$out/$1"/*.exr; do
    cmp "$f" "$out/$2/$(basename "$f")" || { echo "FAIL: $2/$(basename "$f") differs"; exit 1; }
    n=$((n + 1))
  done
  [ "$n" -gt 4 ] || { echo "FAIL: only $n files in $1"; exit 1; }
  echo "$1 = $2: $n files identical"
}

fetch local --terrain "crop=$out/store/crop.tif" --cache-dir "$out/cache"
before=$(ls "$out/cache" | sort)
[ -n "$before" ] || { echo "FAIL: the local server stored no horizons"; exit 1; }
: > "$out/http.log"
fetch remote --terrain "crop=$url" --cache-dir "$out/cache"
compare local remote
[ "$(ls "$out/cache" | sort)" = "$before" ] ||
  { echo "FAIL: the /vsicurl/ server stored new horizons: its disk keys differ"; exit 1; }

# Windowed: the raster read in blocks at start-up (for the coarse levels) rather than whole.
# (A raster this small has its level 0 held after that; one past 128 MiB of heights would have
# its tiles' windows read from the store too.)
fetch local-windowed --terrain "crop=$out/store/crop.tif" --in-memory-mb 0
: > "$out/http.log"
fetch remote-windowed --terrain "crop=$url" --in-memory-mb 0
grep -q "(windowed)" "$out/remote-windowed.log" || { echo "FAIL: not served windowed"; exit 1; }
compare local-windowed remote-windowed

# Read by range requests: 206 answers, and no GET of the whole file.
ranged=$(grep -c '^GET /crop.tif 206 bytes=' "$out/http.log" || true)
whole=$(grep -c '^GET /crop.tif 200 ' "$out/http.log" || true)
bytes=$(awk '$1 == "GET" && $3 == 206 { s += $5 } END { print s + 0 }' "$out/http.log")
size=$(stat -c %s "$out/store/crop.tif")
echo "windowed /vsicurl/ server: $ranged range requests ($bytes bytes), $whole whole-file GETs;" \
  "the COG is $size bytes"
[ "$ranged" -gt 0 ] || { echo "FAIL: no range requests"; cat "$out/http.log"; exit 1; }
[ "$whole" = 0 ] || { echo "FAIL: the whole file was fetched"; exit 1; }
echo ok
