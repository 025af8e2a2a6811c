#!/usr/bin/env bash
# Terrain edits through the command-line client against two replicas: an edit without the
# token is refused (UNAUTHENTICATED) and changes nothing; with it, `deform --servers` applies
# it to both, which end at the same version and digest and then serve identical, changed
# lightmaps; a watcher hears the change with the tiles the reply named; a windowed terrain
# refuses edits (FAILED_PRECONDITION).
#   deform_test.sh TERRALUX_SERVER TERRALUX_CLIENT TERRALUX_BAKE
set -euo pipefail
server=$1 client=$2 bake=$3
out=$(mktemp -d)
pids=()
trap 'kill "${pids[@]}" 2>/dev/null; rm -rf "$out"' EXIT
source "$(dirname "$0")/server_lib.sh"
echo "s3cret-token-0123456789" > "$out/token"
ports=()
for r in a b; do
  start_server "$out/$r.log" --tile-size 128 --auth-token-file "$out/token" --replica-name "$r"
  pids+=("$pid")
  ports+=("$port")
done
A=127.0.0.1:${ports[0]} B=127.0.0.1:${ports[1]}
lightmap() { "$client" --server "$1" lightmap --terrain demo --sun 300,15 --out "$2" 2>/dev/null; }
version() { "$client" --server "$1" info | sed 's/.*version \([0-9]*\),.*/\1/'; }
lightmap "$A" "$out/before"  # caches level 0's geometry on A

"$client" --server "$A" watch --terrain demo --count 1 > "$out/watch.json" &
watcher=$!
sleep 0.5

if "$client" --servers "$A" deform --terrain demo --rect 200,150,41,41 --crater 90 \
    2> "$out/refused.txt"; then
  echo "FAIL: an edit without the token was accepted"; exit 1
fi
grep -q "gRPC code 16" "$out/refused.txt" || { cat "$out/refused.txt"; echo "FAIL: not UNAUTHENTICATED"; exit 1; }
[ "$(version "$A")" = 1 ] || { echo "FAIL: a refused edit changed the version"; exit 1; }

"$client" --servers "$A,$B" deform --terrain demo --rect 200,150,41,41 --crater 90 \
  --token-file "$out/token" > "$out/deform.json"
cat "$out/deform.json" | cut -c1-240
[ "$(version "$A")" = 2 ] && [ "$(version "$B")" = 2 ] || { echo "FAIL: replicas not at version 2"; exit 1; }
wait "$watcher"
/usr/bin/python3 - "$out/deform.json" "$out/watch.json" <<'PY'
import json, sys
replies = [json.loads(l)["change"] for l in open(sys.argv[1])]
heard = [json.loads(l) for l in open(sys.argv[2])]
assert len(replies) == 2 and len(heard) == 1, (len(replies), len(heard))
assert replies[0]["edit_digest"] == replies[1]["edit_digest"] != "0000000000000000"
assert heard[0]["version"] == 2 and heard[0]["tiles"] == replies[0]["tiles"], heard[0]
assert 0 < len(replies[0]["tiles"]) < 16 + 4 + 1, replies[0]["tiles"]
print(f"watcher heard version 2 with {len(heard[0]['tiles'])} invalidated tiles, as replied")
PY

lightmap "$A" "$out/after_a"
lightmap "$B" "$out/after_b"
cmp -s "$out/after_a/mosaic.exr" "$out/after_b/mosaic.exr" ||
  { echo "FAIL: the replicas serve different lightmaps after the same edit"; exit 1; }
! cmp -s "$out/before/mosaic.exr" "$out/after_a/mosaic.exr" ||
  { echo "FAIL: the edit did not change the lightmap"; exit 1; }

"$bake" dem --dem demo:300:2 --out "$out/windowed.tif" 2>/dev/null
start_server "$out/c.log" --tile-size 128 --in-memory-mb 0 --allow-open-mutations --terrain w="$out/windowed.tif"
pids+=("$pid")
if "$client" --servers "127.0.0.1:$port" deform --terrain w --rect 10,10,5,5 --set 100 \
    2> "$out/windowed.txt"; then
  echo "FAIL: a windowed terrain accepted an edit"; exit 1
fi
grep -q "gRPC code 9" "$out/windowed.txt" || { cat "$out/windowed.txt"; echo "FAIL: not FAILED_PRECONDITION"; exit 1; }
echo ok
