#!/usr/bin/env bash
# The peers on the speed-accuracy chart: GRASS r.horizon and SAGA's sky view factor
# (ta_lighting 3), and terralux-bake for a like-for-like time, run as whole processes on the
# chart's crops (peer_score crops) at 8 to 64 directions and over the whole crop, each timed
# (median of REPEAT runs, BAKE_REPEAT for terralux-bake; interleaved by direction count) and
# scored by peer_score against the chart's truth. Replaces the CSV's grass, saga and
# terralux-bake rows; prints the table of docs/speed-accuracy.md. Called by
# bench/speed_accuracy.sh (bench/speed_accuracy.sh --peers-only for it and the chart alone).
#   bench/peers_chart.sh CSV DEM_DIR
# Needs a build (BUILD=build by default), grass-core and saga (deploy/install-deps.sh).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD:-$root/build}
csv=$1 demdir=$2 repeat=${REPEAT:-3} dirs=${DIRS:-8 16 32 64}
# terralux-bake's runs are short (a fraction of a second), so a burst of load on the shared
# machine moves them most: more runs to take the median of.
bake_repeat=${BAKE_REPEAT:-7}
# Beyond the 256 x 256 crop's diagonal (10.9 km at 30 m): both peers search the whole crop,
# as the truth and terralux do.
radius=11000
bake=$build/server/tools/terralux-bake score=$build/bench/peer_score
for tool in grass saga_cmd "$bake" "$score"; do
  command -v "$tool" >/dev/null || { echo "peers_chart: $tool not found" >&2; exit 1; }
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The median wall time of $repeat runs of a command (output discarded), in seconds.
cat > "$work/timed.sh" <<'SH'
timed() {
  local n=$1 i t0 t1; shift
  for ((i = 0; i < n; ++i)); do
    t0=$(date +%s.%N)
    "$@" >/dev/null 2>&1 || { echo "timed: $* failed" >&2; exit 1; }
    t1=$(date +%s.%N)
    echo "$t0 $t1"
  done | awk '{ print $2 - $1 }' | sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'
}
SH
. "$work/timed.sh"
"$score" crops "$demdir" "$work" > "$work/crops.txt"
: > "$work/manifest.tsv"
t=0
while IFS=$'\t' read -r -u 3 crop name; do
  echo "peers_chart: $name" >&2
  # GRASS in its own session: any projected location (the crop has no CRS; r.in.gdal -o),
  # r.horizon timed inside it, so the session's start is not counted.
  grass -c EPSG:32611 "$work/loc$t" -e >/dev/null 2>&1
  grass "$work/loc$t/PERMANENT" --exec bash -c \
    "r.in.gdal -o input='$crop' output=dem --quiet && g.region raster=dem" >/dev/null 2>&1
  cat > "$work/grass$t.sh" <<SH
set -euo pipefail
. "$work/timed.sh"
step=\$(awk -v d="\$1" 'BEGIN { print 360 / d }')
timed $repeat r.horizon -d elevation=dem step=\$step maxdistance=$radius output=hor\$1 --overwrite
mkdir -p "$work/g$t/\$1"
for m in \$(g.list raster pattern="hor\$1_*"); do
  r.out.gdal input=\$m output="$work/g$t/\$1/hor_\${m#hor\$1_}.tif" format=GTiff --quiet 2>/dev/null
done
SH
  for d in $dirs; do
    # Curvature off: the truth and the peers have none. One thread: r.horizon has one.
    s=$(timed "$bake_repeat" "$bake" horizon --dem "$crop" --directions "$d" --no-curvature \
          --threads 1 --out "$work/bake_h${t}_$d.tif")
    printf '%s\tterralux-bake\thorizon D=%s (1 thread, whole process)\t%s\t%s\thorizon\t%s\n' \
      $t "$d" "$d" "$s" "$work/bake_h${t}_$d.tif" >> "$work/manifest.tsv"
    s=$(grass "$work/loc$t/PERMANENT" --exec bash "$work/grass$t.sh" "$d" 2>>"$work/grass.log" |
        tail -1)
    [ -n "$s" ] || { cat "$work/grass.log" >&2; exit 1; }
    printf '%s\tgrass\tr.horizon D=%s (1 thread, whole process)\t%s\t%s\tgrass\t%s\n' \
      $t "$d" "$d" "$s" "$work/g$t/$d" >> "$work/manifest.tsv"
    # SAGA with its OpenMP threads on both cores; terralux-bake svf likewise.
    s=$(timed "$bake_repeat" "$bake" svf --dem "$crop" --directions "$d" --no-curvature \
          --threads 2 --out "$work/bake_s${t}_$d.tif")
    printf '%s\tterralux-bake\tsvf D=%s (2 threads, whole process)\t%s\t%s\tsvf\t%s\n' \
      $t "$d" "$d" "$s" "$work/bake_s${t}_$d.tif" >> "$work/manifest.tsv"
    s=$(timed "$repeat" saga_cmd ta_lighting 3 -DEM "$crop" -SVF "$work/saga${t}_$d.sdat" \
          -RADIUS $radius -NDIRS "$d" -METHOD 0)
    printf '%s\tsaga\tta_lighting 3 D=%s (2 threads, whole process)\t%s\t%s\tsvf\t%s\n' \
      $t "$d" "$d" "$s" "$work/saga${t}_$d.sdat" >> "$work/manifest.tsv"
    echo "  D=$d done" >&2
  done
  t=$((t + 1))
done 3< "$work/crops.txt"
"$score" score "$demdir" "$work/manifest.tsv" "$csv"
