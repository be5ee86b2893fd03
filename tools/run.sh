#!/usr/bin/env bash
# The README's first command: installs what is missing, builds, and starts the service
# (`pkbarrier serve`) on its embedded defaults: 127.0.0.1:8080, in-process queue and
# cache, operations and results kept in pkbarrier-data/ (SQLite) across restarts.
# Configure with PKB_* environment variables or flags passed to this script, e.g.
#   bash tools/run.sh --port 9000 --workers 2
# Stop it with Ctrl-C (SIGINT) or SIGTERM: it drains and exits 0.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install_deps.sh
PKB_BUILD_DIR=build bash tools/build.sh
exec build/server/pkbarrier serve "$@"
