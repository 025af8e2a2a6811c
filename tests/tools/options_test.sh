#!/usr/bin/env bash
# Command-line options of all four programs, from one table: a malformed number, a value out
# of its declared range and an unknown option each end the program before any work with
# exit code 1 (every program's error code) and ONE line on stderr that names the option.
# Every option the table names is listed by --help. An option given twice takes its last
# value.
#   options_test.sh TERRALUX_BAKE TERRALUX_SERVER TERRALUX TERRALUX_VIEW
set -uo pipefail
declare -A prog=([bake]=$1 [server]=$2 [cli]=$3 [view]=$4)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
failures=0

# program | option the line must name | arguments (no server is ever reached: the values are
# refused first; the timeout catches a program that went on to work instead)
table=$(cat <<'TABLE'
bake   | --directions | svf --dem demo:32 --out OUT/a.tif --directions 1x
bake   | --threads    | svf --dem demo:32 --out OUT/a.tif --threads 100000
bake   | --sun        | shadow --dem demo:32 --out OUT/a.tif --sun 180,abc
bake   | --lat        | sun --time 2024-06-21T10:00Z --lat 91 --lon 8
bake   | --bogus      | svf --dem demo:32 --out OUT/a.tif --bogus 3
server | --workers    | --listen 127.0.0.1:0 --workers 12abc
server | --workers    | --listen 127.0.0.1:0 --workers 100000
server | --tile-size  | --listen 127.0.0.1:0 --tile-size 8
server | --cache-mb   | --listen 127.0.0.1:0 --cache-mb 0
server | --max-unary-per-client | --listen 127.0.0.1:0 --max-unary-per-client 0
server | --max-unary-per-client | --listen 127.0.0.1:0 --max-unary-per-client 8x
server | --cache-dir-mb | --listen 127.0.0.1:0 --cache-dir-mb -1
server | --cache-dir-mb | --listen 127.0.0.1:0 --cache-dir-mb 1.5
server | --horizon-method | --listen 127.0.0.1:0 --horizon-method scan
server | --redis-lease-ms | --listen 127.0.0.1:0 --redis-lease-ms 50
server | --redis      | --listen 127.0.0.1:0 --redis 127.0.0.1:1
server | --redis      | --listen 127.0.0.1:0 --cache-dir OUT/c --redis 127.0.0.1
server | --bogus      | --listen 127.0.0.1:0 --bogus
server | --terrain    | --listen 127.0.0.1:0 --terrain a=/x.tif --terrain a=/y.tif
server | --memory-budget-mb | --listen 127.0.0.1:0 --memory-budget-mb 8
server | --idle-timeout | --listen 127.0.0.1:0 --idle-timeout 0
server | --max-connections | --listen 127.0.0.1:0 --max-connections 0
cli    | --timeout    | --server 127.0.0.1:1 info --timeout -3
cli    | --level      | --server 127.0.0.1:1 lightmap --terrain demo --out OUT --sun 1,2 --level 1.5
cli    | --parallel   | --server 127.0.0.1:1 lightmap --terrain demo --out OUT --sun 1,2 --parallel 100000
cli    | --steps      | --server 127.0.0.1:1 timelapse --terrain demo --out OUT --sun 1,2 --steps 0 --to-azimuth 9
cli    | --rect       | --server 127.0.0.1:1 deform --terrain demo --rect 0,0,-4,4 --add 1
cli    | --bogus      | --server 127.0.0.1:1 info --bogus
view   | --max-tiles  | --server 127.0.0.1:1 --snapshot OUT/a.png --max-tiles many
view   | --detail     | --server 127.0.0.1:1 --snapshot OUT/a.png --detail 2
view   | --camera     | --server 127.0.0.1:1 --snapshot OUT/a.png --camera 0,0,100,0,95
view   | --time       | --server 127.0.0.1:1 --snapshot OUT/a.png --time 2024-06-21T10:00
view   | --size       | --server 127.0.0.1:1 --snapshot OUT/a.png --size 800x8
view   | --size       | --server 127.0.0.1:1 --snapshot OUT/a.png --size 800x600.5
view   | --size       | --server 127.0.0.1:1 --snapshot OUT/a.png --size 800
view   | --bogus      | --server 127.0.0.1:1 --snapshot OUT/a.png --bogus
cli    | --tls-cert   | --server 127.0.0.1:1 info --tls-ca OUT/ca.pem --tls-cert OUT/c.pem
cli    | --tls-key    | --server 127.0.0.1:1 info --tls-ca OUT/ca.pem --tls-key OUT/k.pem
cli    | --tls-ca     | --server 127.0.0.1:1 info --tls-cert OUT/c.pem --tls-key OUT/k.pem
view   | --tls-cert   | --server 127.0.0.1:1 --snapshot OUT/a.png --tls-ca OUT/ca.pem --tls-cert OUT/c.pem
server | --tls-cert   | --listen 127.0.0.1:0 --tls-cert OUT/c.pem
TABLE
)

while IFS='|' read -r name option args; do
  name=${name// /} option=${option// /}
  args=${args//OUT/$out}
  # shellcheck disable=SC2086  # the arguments are split on purpose
  timeout 20 "${prog[$name]}" $args > "$out/stdout" 2> "$out/stderr"
  rc=$?
  lines=$(wc -l < "$out/stderr")
  if [[ $rc -ne 1 || $lines -ne 1 ]] || ! grep -q -- "$option" "$out/stderr"; then
    echo "FAIL: $name $args: rc $rc (want 1), $lines stderr lines (want 1), naming $option?"
    sed 's/^/    /' "$out/stderr" | head -5
    failures=$((failures + 1))
  else
    echo "ok   $name $option: $(cat "$out/stderr")"
  fi
  # The option is declared, so --help lists it (unless it is the unknown one).
  if [[ $option != --bogus ]]; then
    help=$("${prog[$name]}" $([[ $name == bake ]] && echo svf) --help 2>&1)
    grep -q -- "^  $option " <<< "$help" || {
      echo "FAIL: $name --help does not list $option"
      failures=$((failures + 1))
    }
  fi
done <<< "$table"

# Given twice, the last value counts (common/options.h; each is checked): 8 then 4
# directions write 4 bands (one a direction), 4 then 8 write 8.
for pair in "8 4" "4 8"; do
  read -r first last <<< "$pair"
  if ! timeout 20 "${prog[bake]}" horizon --dem demo:32 --out "$out/twice.tif" --directions "$first" \
      --directions "$last" 2> "$out/stderr"; then
    echo "FAIL: --directions $first --directions $last was refused: $(cat "$out/stderr")"
    failures=$((failures + 1))
  elif ! gdalinfo "$out/twice.tif" | grep -c "^Band " | grep -qx "$last"; then
    echo "FAIL: --directions $first --directions $last did not write $last bands"
    failures=$((failures + 1))
  else
    echo "ok   --directions $first --directions $last: $last bands (the last counts)"
  fi
done

[[ $failures -eq 0 ]] || { echo "$failures failures"; exit 1; }
echo "all $(wc -l <<< "$table") rows refused with one line naming the option"
