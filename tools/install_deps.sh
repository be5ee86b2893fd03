#!/usr/bin/env bash
# Installs what pkbarrier needs to build and test, from Debian's packages only, and
# only what is missing (a second run is a no-op). Needs root (apt-get).
#   libeigen3-dev libsundials-dev    core/ (linear algebra, CVODE)
#   nlohmann-json3-dev               api/ (JSON contract)
#   libssl-dev                       api/ (OpenSSL's libcrypto: SHA-256 of the canonical
#                                    request, base64 of value grids; docs/DEPENDENCIES.md)
#   libcpp-httplib-dev libspdlog-dev server/ (the HTTP service and its logs)
#   prometheus-cpp-dev               server/ (the metrics: prometheus-cpp's core and its text
#                                    serializer, served by our own /metrics route)
#   libcli11-dev                     server/ (CLI11: the flags, environment variables, ranges
#                                    and --help of `pkbarrier serve` and `pkbarrier analyze`)
#   libnetcdf-dev                    api/ (netCDF-C, with HDF5 under it: the NetCDF-4/CF export
#                                    of value functions, GET /v1/results/{hash}/values.nc and
#                                    `analyze --format netcdf`; found by pkg-config `netcdf`)
#   netcdf-bin                       tests/ (`ncdump -h` checks the exports' dimensions, units
#                                    and attributes; the test skips, saying so, without it)
#   libsqlite3-dev                   server/ (SQLite: the embedded durable store of operations,
#                                    results and intermediates, server/src/store/; issue 13)
#   libhiredis-dev                   server/ (hiredis: the client of the distributed store,
#                                    `--store redis://…` and `pkbarrier worker`; issue 13)
#   redis-server                     tests/cli (the distributed store's tests start their own
#                                    redis-server on a free loopback port; they skip, saying
#                                    so, only where it is missing) and docker/compose.yaml
#   prometheus                       tests/server (promtool check metrics on /metrics; the
#                                    test fails without it)
#   libgtest-dev libgmock-dev        tests/ (GoogleTest)
#   libbenchmark-dev                 bench/ (Google Benchmark)
#   cmake g++ pkg-config             the build
#   python3                          tests/ (Architecture.DiagramIsCurrent runs
#                                    tools/architecture_diagram.py --check)
#   wrk curl                         bench/http_bench.sh (HTTP benchmarks of `pkbarrier serve`)
#   clang-14 libclang-rt-14-dev      tools/fuzz.sh (libFuzzer and the ASan/UBSan runtimes
#                                    of clang 14: -fsanitize=fuzzer,address,undefined)
#   chromium                         tests/e2e (the dashboard's end-to-end test, driven by the
#                                    npm playwright-core: Debian's browser, as no browser build
#                                    can be downloaded here)
#   nodejs npm                       tools/lint_openapi.sh (Redocly CLI from npm, pinned in
#                                    package-lock.json); installed only when `node` or `npm`
#                                    is not on PATH, so a Node.js already installed (e.g.
#                                    NodeSource's, which bundles npm) is left alone. The
#                                    pinned @redocly/cli needs Node >= 20.19: bookworm's own
#                                    nodejs (18) is too old for it, and the lint says so.
#                                    npm ci (tools/build.sh) also installs plotly.js-dist-min,
#                                    which the build embeds into the binary (the dashboard).
set -euo pipefail
packages=(cmake g++ make pkg-config python3 libeigen3-dev libsundials-dev nlohmann-json3-dev libssl-dev
  libnetcdf-dev netcdf-bin libcpp-httplib-dev libspdlog-dev prometheus-cpp-dev libcli11-dev libsqlite3-dev libhiredis-dev redis-server prometheus
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-14 libclang-rt-14-dev wrk curl chromium)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  for p in nodejs npm; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
fi
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all packages present"
  exit 0
fi
echo "install_deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
