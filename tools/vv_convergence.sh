#!/usr/bin/env bash
# The convergence study of the 5-D capture region at (850, 780) ft/s (docs/VV_CONVERGENCE.md),
# from a Release build: every run of bench/vv_convergence, then the tables and the figure.
# About an hour on a 2-core machine. Usage: bash tools/vv_convergence.sh [BUILD_DIR]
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
"$tool" validate "$data/vv_validation.csv" 100 30
"$tool" validate "$data/vv_validation_psi_fine.csv" 100 30 psi_fine
python3 tools/vv_convergence_report.py "$data"/vv_convergence*.csv docs/figures/vv_convergence.svg --tau 30
