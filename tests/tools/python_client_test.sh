#!/usr/bin/env bash
# The Python client (Debian's python3-grpcio, modules generated from the proto) fetches a
# lightmap tile from a real terralux-server.
set -euo pipefail
server=$1 pythonpath=$2 script=$3 out=$(mktemp -d)
trap 'kill "$pid" 2>/dev/null || true; rm -rf "$out"' EXIT
source "$(dirname "$0")/start_server.sh"
summary=$(PYTHONPATH="$pythonpath" /usr/bin/python3 "$script" --server "127.0.0.1:$port" \
  --terrain demo --sun 135,35 --tile 0,1,0 --out "$out/tile.ppm")
echo "$summary"
/usr/bin/python3 - "$summary" "$out/tile.ppm" <<'PY'
import json, sys
s = json.loads(sys.argv[1])
assert (s["width"], s["height"]) == (256, 257), s  # east edge tile of 512 samples: 256 wide
assert 20 < s["mean"] < 250, s                      # a lit picture, neither black nor white
assert abs(s["sun_elevation_deg"] - 35) < 1e-9, s
data = open(sys.argv[2], "rb").read()
assert data.startswith(b"P6\n256 257\n255\n") and len(data) == 15 + 256 * 257 * 3
PY
# A bad request reaches Python as the server's status.
if PYTHONPATH="$pythonpath" /usr/bin/python3 "$script" --server "127.0.0.1:$port" \
    --terrain nope --out "$out/x.ppm" 2>"$out/err"; then
  echo "unknown terrain accepted"; exit 1
fi
grep -q "NOT_FOUND" "$out/err"
echo "python client: ok"
