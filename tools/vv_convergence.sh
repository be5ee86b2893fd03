#!/usr/bin/env bash
# The convergence study of the 5-D capture region at (850, 780) ft/s (docs/VV_CONVERGENCE.md),
# from a Release build: every run of bench/vv_convergence, then the tables and the figure.
# About an hour and a half on a 2-core machine. Usage: bash tools/vv_convergence.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
[ -x "$build/bench/vv_convergence" ] || bash tools/build.sh
tool="$build/bench/vv_convergence"
data=docs/data
"$tool" study "$data/vv_convergence.csv"
"$tool" cases "$data/vv_convergence_more.csv" vp9 ve9 delta10
"$tool" long "$data/vv_convergence_long.csv"
"$tool" windows "$data/vv_convergence_windows.csv"
"$tool" cases "$data/vv_convergence_combined.csv" psi_fine_speeds7
# validate exits 1 when any run disagrees; its CSVs are what the docs read, so go on.
validate() { "$tool" validate "$@" || echo "validate $1: some runs disagree (see the CSV)"; }
validate "$data/vv_validation.csv" 100 30
validate "$data/vv_validation_psi_fine.csv" 100 30 psi_fine
"$tool" long "$data/vv_convergence_long_ve9.csv" ve9
# The validation grids, (X, Y) and ψ refined together (about 4 and 13 minutes), then the one
# state that still disagrees: E's controls searched directly, and capture within 5 s down to
# 133 ft and 1° (about 6 minutes for the finest). The region cache lets probe reuse the solves.
# The cache holds about 0.3 GB; a directory made here is removed at the end.
if [ -z "${PKB_VV_REGION_CACHE:-}" ]; then
  PKB_VV_REGION_CACHE=$(mktemp -d)
  trap 'rm -rf "$PKB_VV_REGION_CACHE"' EXIT
fi
export PKB_VV_REGION_CACHE
validate "$data/vv_validation_xy_psi_fine.csv" 100 30 xy_psi_fine
validate "$data/vv_validation_xy_psi_finer.csv" 100 30 xy_psi_finer
# Labelled by the two finest grids together: draws within their uncertainty band set apart.
validate "$data/vv_validation_decided.csv" 100 30 xy_psi_finer xy_psi_fine
{
  "$tool" respond 30 -6529.3 -1000.9 -0.44131 8
  for grid in psi_fine xy_psi_fine xy_psi_finer xy_psi_finest; do
    "$tool" probe "$grid" 5 -6529.3 -1000.9 -0.44131
  done
  for grid in base ve9; do  # does the V_e axis's resolution decide E's feedback there?
    "$tool" probe "$grid" 30 -6529.3 -1000.9 -0.44131
  done
} > "$data/vv_validation_state_b.txt"  # with each solve's snapshot rows (the CSV columns of study)
python3 tools/vv_convergence_report.py "$data"/vv_convergence*.csv docs/figures/vv_convergence.svg --tau 30
