#!/usr/bin/env bash
# The README's first command: installs what is missing, builds, and runs pkbarrier on its
# embedded defaults. Until the HTTP service lands (`pkbarrier serve`, issue 3) this runs
# the chapter V dispersal analysis through the CLI and prints its JSON result.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install_deps.sh
PKB_BUILD_DIR=build bash tools/build.sh
exec build/server/pkbarrier analyze examples/chapter5_dispersal.json
