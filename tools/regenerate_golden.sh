#!/usr/bin/env bash
# Regenerates the golden results compared by tests/cli/golden_test.cc.
#
# For every tests/data/chapter5_*.request.json (the chapter V dispersal and partition
# requests) it runs the built `pkbarrier analyze` and writes the full result to the
# matching tests/data/chapter5_*.golden.json. Run it only after an intended change of
# the numerics or of the result contract, then review the diff of the golden files
# (nu_star, x_ds, lambda_t0 should move only if the change was meant to move them).
#
# usage: tools/regenerate_golden.sh [BUILD_DIR]
#   BUILD_DIR  the CMake build directory holding server/pkbarrier (default: build)
# Fails (leaving the old golden file in place) if pkbarrier exits non-zero.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-build}"
case "$build" in /*) ;; *) build="$root/$build" ;; esac
exe="$build/server/pkbarrier"
if [[ ! -x "$exe" ]]; then
  echo "regenerate_golden.sh: $exe not found; build first (cmake --build $build)" >&2
  exit 2
fi

shopt -s nullglob
requests=("$root"/tests/data/chapter5_*.request.json)
if (( ${#requests[@]} == 0 )); then
  echo "regenerate_golden.sh: no tests/data/chapter5_*.request.json" >&2
  exit 2
fi
for request in "${requests[@]}"; do
  golden="${request%.request.json}.golden.json"
  tmp="$(mktemp "${golden}.XXXXXX")"
  if ! "$exe" analyze "$request" > "$tmp"; then
    rm -f "$tmp"
    echo "regenerate_golden.sh: pkbarrier failed on $request" >&2
    exit 1
  fi
  chmod 644 "$tmp"  # mktemp creates 0600
  mv "$tmp" "$golden"
  echo "wrote ${golden#"$root"/}"
done
