#!/usr/bin/env bash
# Progress into a file (stderr not a terminal) is one line per update: the CLI's four tiles of
# the demo terrain give four lines "terralux: N/4 tiles", no carriage return, no two updates
# on one line. Under `script` (a terminal) the same updates rewrite one line instead.
set -euo pipefail
server=$1 client=$2 out=$(mktemp -d)
trap 'kill "$pid" 2>/dev/null || true; rm -rf "$out"' EXIT
source "$(dirname "$0")/start_server.sh"
"$client" --server "127.0.0.1:$port" lightmap --terrain demo --sun 135,35 --out "$out/lm" \
  2> "$out/err"
cat "$out/err"
if grep -q $'\r' "$out/err"; then echo "a carriage return in a log"; exit 1; fi
updates=$(grep -c '^terralux: [0-9]*/4 tiles$' "$out/err" || true)
[ "$updates" -eq 4 ] || { echo "expected 4 progress lines, got $updates"; exit 1; }
if grep 'tiles.*tiles' "$out/err"; then echo "two updates on one line"; exit 1; fi
# On a terminal: the updates rewrite one line in place (all four on one line of the log).
if command -v script > /dev/null; then
  script -qec "'$client' --server 127.0.0.1:$port lightmap --terrain demo --sun 135,35 --out '$out/tty'" \
    /dev/null > "$out/tty.log" < /dev/null
  grep -a -q '1/4 tiles.*4/4 tiles' "$out/tty.log" ||
    { cat -A "$out/tty.log"; echo "no in-place progress on a terminal"; exit 1; }
fi
echo ok
