#!/usr/bin/env bash
# Special files where the server's --cache-dir keeps horizons: a FIFO (whose open would wait
# for a writer for ever), a symlink to /dev/zero, a directory and a truncated file take the
# places of the cached levels. The server recomputes every one (each tile is served), says
# which were not regular files, writes real files back, and SIGTERM ends it within seconds.
#   cache_files_test.sh TERRALUX_SERVER TERRALUX_CLIENT
set -euo pipefail
server=$1 client=$2
out=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill -9 $pid 2>/dev/null; rm -rf "$out"' EXIT
source "$(dirname "$0")/server_lib.sh"

fetch_levels() {  # every tile of levels 0 to 3, each client call bounded
  for level in 0 1 2 3; do
    timeout 60 "$client" --server "127.0.0.1:$port" lightmap --terrain demo --sun 135,35 \
      --level $level --out "$out/$1-L$level" 2>/dev/null ||
      { cat "$out/server.log"; echo "FAIL: level $level not served ($1)"; exit 1; }
  done
}

start_server "$out/server.log" --tile-size 64 --cache-dir "$out/cache"
fetch_levels first
kill "$pid"; wait "$pid" || true
mapfile -t files < <(ls "$out/cache"/*.horizons | sort)
[ "${#files[@]}" -eq 4 ] || { ls -la "$out/cache"; echo "FAIL: expected 4 cached levels"; exit 1; }
for f in "${files[@]}"; do rm "$f"; done
mkfifo "${files[0]}"
ln -s /dev/zero "${files[1]}"
mkdir "${files[2]}"
head -c 1000 /dev/urandom > "${files[3]}"

start_server "$out/server.log" --tile-size 64 --cache-dir "$out/cache"
fetch_levels second
for level in 0 1 2 3; do
  n=$(ls "$out/second-L$level"/tile_*.exr | wc -l)
  [ "$n" -eq "$(ls "$out/first-L$level"/tile_*.exr | wc -l)" ] || { echo "FAIL: level $level: $n tiles"; exit 1; }
done
grep -c "not a regular file" "$out/server.log" | grep -qx 3 ||
  { cat "$out/server.log"; echo "FAIL: the FIFO, the device link and the folder were not named"; exit 1; }
grep -q "is damaged" "$out/server.log" || { echo "FAIL: the truncated file was not named"; exit 1; }
for f in "${files[@]}"; do
  [ -f "$f" ] && [ ! -L "$f" ] || { ls -la "$out/cache"; echo "FAIL: $f not written back as a file"; exit 1; }
done
kill -TERM "$pid"
for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$pid" 2>/dev/null; then echo "FAIL: SIGTERM did not end the server within 5 s"; exit 1; fi
pid=

# A cache folder that cannot take a store (a file-size limit of 4 MB stands in for a full
# disk): every tile is served, the failure is logged, no temporary file is left.
printf '#!/bin/sh\nexec prlimit --fsize=4000000 "%s" "$@"\n' "$server" > "$out/limited"
chmod +x "$out/limited"
real_server=$server
server=$out/limited
start_server "$out/full.log" --tile-size 64 --cache-dir "$out/full-cache"
server=$real_server
timeout 60 "$client" --server "127.0.0.1:$port" lightmap --terrain demo --sun 135,35 \
  --out "$out/full" 2>/dev/null || { cat "$out/full.log"; echo "FAIL: not served with a full cache"; exit 1; }
grep -q "cannot write cache file .*File too large" "$out/full.log" ||
  { cat "$out/full.log"; echo "FAIL: the failed store was not logged"; exit 1; }
if ls "$out/full-cache" | grep -q '\.tmp$'; then ls -la "$out/full-cache"; echo "FAIL: a temporary file was left"; exit 1; fi
kill "$pid"; wait "$pid" || true; pid=

# The same for the files read at start-up: a FIFO as the token file is refused at once.
mkfifo "$out/token"
rc=0
timeout 5 "$server" --listen 127.0.0.1:0 --auth-token-file "$out/token" 2> "$out/token.log" || rc=$?
[ "$rc" -eq 1 ] && grep -q "auth-token-file: .*not a regular file" "$out/token.log" ||
  { cat "$out/token.log"; echo "FAIL: a FIFO token file gave rc $rc"; exit 1; }
echo ok
