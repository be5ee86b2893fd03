#!/usr/bin/env bash
# Lints the OpenAPI document api/openapi/openapi.json with Redocly CLI (the npm package
# @redocly/cli, pinned to an exact version in package.json and package-lock.json; rules in
# redocly.yaml: the recommended set). Installs node_modules/ from the lock file with
# `npm ci` when it is missing. Fails on any lint error.
set -euo pipefail
cd "$(dirname "$0")/.."
for tool in node npm npx; do
  command -v "$tool" >/dev/null || { echo "lint_openapi: $tool not found (tools/install_deps.sh installs it)" >&2; exit 1; }
done
# The pinned @redocly/cli (package.json) requires Node >= 20.19 (Debian bookworm's own
# nodejs is 18): say so rather than fail obscurely.
if ! node -e 'const [a, b] = process.versions.node.split(".").map(Number); process.exit(a > 20 || (a === 20 && b >= 19) ? 0 : 1)'; then
  echo "lint_openapi: Node $(node --version) is too old for @redocly/cli; it needs >= 20.19" >&2
  exit 1
fi
if [ ! -x node_modules/.bin/redocly ]; then
  echo "lint_openapi: npm ci"
  npm ci --no-audit --no-fund
fi
export REDOCLY_TELEMETRY=off REDOCLY_SUPPRESS_UPDATE_NOTICE=true
npx --no-install redocly lint api/openapi/openapi.json
