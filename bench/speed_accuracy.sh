#!/usr/bin/env bash
# Speed against accuracy, one command: runs build/bench/speed_accuracy (every configuration
# timed and scored against the ground truth, in one run) and draws the chart with gnuplot.
#   bench/speed_accuracy.sh        -> docs/speed-accuracy.csv, .md (table) and .png (chart)
# Needs a build (BUILD=build by default) and gnuplot (deploy/install-deps.sh).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD:-$root/build}
docs=$root/docs
"$build/bench/speed_accuracy" "$docs/speed-accuracy.csv" "$docs/speed-accuracy-table.md" \
  "$root/../shared/data/dem"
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
for (t, fam), rs in groups.items():
    with open(f"{sys.argv[2]}/t{t}_{fam.replace(' ', '_')}.dat", "w") as f:
        for r in sorted(rs, key=lambda r: float(r["seconds"])):
            f.write(f'{r["seconds"]} {max(float(r["horizon_mean_deg"]), 1e-3)} {r["directions"]}\n')
for t, name in enumerate(terrains):
    with open(f"{sys.argv[2]}/t{t}_pareto.dat", "w") as f:
        for r in sorted((r for r in rows if r["terrain"] == name and r["pareto"] == "1"),
                        key=lambda r: float(r["seconds"])):
            f.write(f'{r["seconds"]} {max(float(r["horizon_mean_deg"]), 1e-3)}\n')
    open(f"{sys.argv[2]}/t{t}_name.txt", "w").write(name)
PY
families="reference sweep scan seed far_field"
plots() {
  local t=$1 out="" i=1
  for fam in $families; do
    [ -f "$work/t${t}_${fam}.dat" ] || continue
    out+="'$work/t${t}_${fam}.dat' using 1:2 with linespoints lw 2 pt $((i + 5)) title '${fam/_/ }', "
    i=$((i + 1))
  done
  out+="'$work/t${t}_pareto.dat' using 1:2 with lines dt 2 lw 3 lc rgb 'black' title 'Pareto front'"
  echo "$out"
}
ntr=$(ls "$work"/t*_name.txt | wc -l)
{
  echo "set terminal pngcairo size $((640 * ntr)),520 font 'sans,10'"
  echo "set output '$docs/speed-accuracy.png'"
  echo "set multiplot layout 1,$ntr"
  echo "set logscale xy; set grid; set key top right"
  echo "set xlabel 'seconds (256 x 256, 2 threads, median of 3)'"
  echo "set ylabel 'mean horizon error at any azimuth (degrees)'"
  for ((t = 0; t < ntr; ++t)); do
    echo "set title '$(cat "$work/t${t}_name.txt")'"
    echo "plot $(plots $t)"
  done
  echo "unset multiplot"
} > "$work/chart.gp"
gnuplot "$work/chart.gp" 2>/dev/null || { sed -i 's/pngcairo/png/' "$work/chart.gp"; gnuplot "$work/chart.gp"; }
echo "wrote $docs/speed-accuracy.csv, $docs/speed-accuracy-table.md, $docs/speed-accuracy.png"
