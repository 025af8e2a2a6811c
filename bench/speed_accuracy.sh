#!/usr/bin/env bash
# Speed against accuracy, one command: runs build/bench/speed_accuracy (every configuration
# timed and scored against the ground truth, in one run) and draws the chart with gnuplot:
# horizon error against time (top row), and the whole lightmap's error against the path
# tracer against the time of horizons plus one relight (middle row), and the sky view
# factor's error against time (bottom row). GRASS r.horizon, SAGA's sky view factor and
# terralux-bake, as whole processes, are points on the top and bottom rows
# (bench/peers_chart.sh, skipped with a warning without grass or saga_cmd).
#   bench/speed_accuracy.sh        -> docs/speed-accuracy.csv, .md (table) and .png (chart)
#   bench/speed_accuracy.sh --peers-only   the peers' rows again, and the chart
#   bench/speed_accuracy.sh --chart-only   the chart from the CSV as it is
# Needs a build (BUILD=build by default) and gnuplot (deploy/install-deps.sh).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD:-$root/build}
docs=$root/docs
dems=$root/../shared/data/dem
mode=${1:-all}
if [ "$mode" = all ]; then
  "$build/bench/speed_accuracy" "$docs/speed-accuracy.csv" "$docs/speed-accuracy-table.md" "$dems"
fi
if [ "$mode" != --chart-only ]; then
  if command -v grass >/dev/null && command -v saga_cmd >/dev/null; then
    bash "$root/bench/peers_chart.sh" "$docs/speed-accuracy.csv" "$dems"
  else
    echo "speed_accuracy: grass or saga_cmd missing: the chart has no peers" >&2
  fi
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# One data file per (terrain, family) for gnuplot, and one for the Pareto front.
/usr/bin/python3 - "$docs/speed-accuracy.csv" "$work" <<'PY'
import csv, sys, collections
rows = list(csv.DictReader(open(sys.argv[1])))
terrains = sorted({r["terrain"] for r in rows})
groups = collections.defaultdict(list)
for r in rows:
    groups[(terrains.index(r["terrain"]), r["family"])].append(r)
# A file per (terrain, family) and measure, of the rows that have it: the peers leave the
# columns they cannot fill empty (GRASS has no sky view factor, SAGA no horizons, neither a
# lightmap).
def write(path, rs, x, y, floor):
    rs = [r for r in rs if r[y] != ""]
    if rs:
        with open(path, "w") as f:
            for r in sorted(rs, key=x):
                f.write(f'{x(r)} {max(float(r[y]), floor)} {r["directions"]}\n')
secs = lambda r: float(r["seconds"])
for (t, fam), rs in groups.items():
    name = fam.replace(' ', '_')
    write(f"{sys.argv[2]}/t{t}_{name}.dat", rs, secs, "horizon_mean_deg", 1e-3)
    write(f"{sys.argv[2]}/svf{t}_{name}.dat", rs, secs, "svf_mean_abs", 1e-4)
for t, name in enumerate(terrains):
    with open(f"{sys.argv[2]}/t{t}_pareto.dat", "w") as f:
        for r in sorted((r for r in rows if r["terrain"] == name and r["pareto"] == "1"),
                        key=lambda r: float(r["seconds"])):
            f.write(f'{r["seconds"]} {max(float(r["horizon_mean_deg"]), 1e-3)}\n')
    open(f"{sys.argv[2]}/t{t}_name.txt", "w").write(name)
# Lightmap error: every family with the neighbourhood bounce (the default), and sweep with
# each form.
for (t, fam), rs in groups.items():
    forms = ["none", "neighbourhood", "local"] if fam.startswith("sweep") else ["neighbourhood"]
    for form in forms:
        lm = [r for r in rs if "normal table" not in r["config"] and r[f"lm_{form}_rel_rms"] != ""]
        if not lm:
            continue
        with open(f"{sys.argv[2]}/lm{t}_{fam.replace(' ', '_')}_{form}.dat", "w") as f:
            for r in sorted(lm, key=lambda r: float(r["seconds"])):
                secs = float(r["seconds"]) + float(r[f"lm_{form}_relight_seconds"])
                f.write(f'{secs} {max(float(r[f"lm_{form}_rel_rms"]), 1e-4)} {r["directions"]}\n')
PY
families="reference sweep scan seed far_field"
# The sun's own horizon changes the lightmap only (its horizons are sweep's): its own series
# in the lightmap row.
lmfamilies="$families sweep_own_sun"
# The peers and terralux-bake (whole processes, bench/peers_chart.sh): large points in
# colours of their own, no lines. Arguments: the data file prefix, the peer families.
peerplots() {
  local prefix=$1 out="" fam style title; shift
  for fam in "$@"; do
    [ -f "$work/${prefix}_${fam}.dat" ] || continue
    case $fam in
      grass) style="pt 9 ps 2.2 lc rgb '#d62728'"
             title="GRASS r.horizon (whole process, 1 thread)" ;;
      saga) style="pt 11 ps 2.2 lc rgb '#9467bd'"
            title="SAGA sky view factor (whole process, 2 threads)" ;;
      terralux-bake) style="pt 5 ps 1.8 lc rgb '#2ca02c'"
                     title="terralux-bake (whole process, as the peers)" ;;
      *) continue ;;
    esac
    out+="'$work/${prefix}_${fam}.dat' using 1:2 with points $style title '$title', "
  done
  echo "$out"
}
plots() {
  local t=$1 out="" i=1
  for fam in $families; do
    [ -f "$work/t${t}_${fam}.dat" ] || continue
    out+="'$work/t${t}_${fam}.dat' using 1:2 with linespoints lw 2 pt $((i + 5)) title '${fam/_/ }', "
    i=$((i + 1))
  done
  out+="$(peerplots "t$t" terralux-bake grass)"
  out+="'$work/t${t}_pareto.dat' using 1:2 with lines dt 2 lw 3 lc rgb 'black' title 'Pareto front'"
  echo "$out"
}
svfplots() {
  local t=$1 out="" i=1
  for fam in $families; do
    [ -f "$work/svf${t}_${fam}.dat" ] || continue
    out+="'$work/svf${t}_${fam}.dat' using 1:2 with linespoints lw 2 pt $((i + 5)) title '${fam/_/ }', "
    i=$((i + 1))
  done
  out+="$(peerplots "svf$t" terralux-bake saga)"
  echo "${out%, }"
}
lmplots() {
  local t=$1 out="" i=1 f
  for fam in $lmfamilies; do
    for form in none neighbourhood local; do
      f="$work/lm${t}_${fam}_${form}.dat"
      [ -f "$f" ] || continue
      local style="lw 2 pt $((i + 5))"
      [ "$form" = neighbourhood ] || style="dt 2 lw 2 pt $((i + 5))"
      out+="'$f' using 1:2 with linespoints $style title '${fam//_/ }, ${form}', "
      i=$((i + 1))
    done
  done
  out+="0.02 with lines dt 3 lw 2 lc rgb 'black' title 'target 2 %'"
  echo "$out"
}
ntr=$(ls "$work"/t*_name.txt | wc -l)
# One row of panels, a terrain each: title suffix, the function that lists its plots.
panels() {
  for ((t = 0; t < ntr; ++t)); do
    echo "set title '$(cat "$work/t${t}_name.txt")$1'"
    echo "plot $($2 $t)"
  done
}
{
  echo "set terminal pngcairo size $((640 * ntr)),1560 font 'sans,10'"
  echo "set output '$docs/speed-accuracy.png'"
  echo "set multiplot layout 3,$ntr"
  echo "set logscale xy; set grid; set key top right"
  echo "set xlabel 'seconds (256 x 256, 2 threads, median of 3; peers: whole process)'"
  echo "set ylabel 'mean horizon error at any azimuth (degrees)'"
  echo "set key bottom right font 'sans,8'"  # the corner no configuration reaches
  panels "" plots
  echo "set xlabel 'seconds: horizons + one relight (256 x 256, 2 threads, median of 3)'"
  echo "set ylabel 'lightmap relative RMS against the path tracer'"
  echo "set key top right font 'sans,8'"
  panels ": whole lightmap" lmplots
  echo "set xlabel 'seconds (256 x 256, 2 threads, median of 3; peers: whole process)'"
  echo "set ylabel 'mean sky view factor error'"
  echo "set key top right font 'sans,8'"
  panels ": sky view factor" svfplots
  echo "unset multiplot"
} > "$work/chart.gp"
gnuplot "$work/chart.gp" 2>/dev/null || { sed -i 's/pngcairo/png/' "$work/chart.gp"; gnuplot "$work/chart.gp"; }
echo "wrote $docs/speed-accuracy.csv, $docs/speed-accuracy-table.md, $docs/speed-accuracy.png"
