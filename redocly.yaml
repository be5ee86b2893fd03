# Redocly CLI configuration: lints api/openapi/openapi.json (tools/lint_openapi.sh, CI).
# The recommended ruleset; the two rules turned off below say why.
extends:
  - recommended
rules:
  # The project has not chosen a licence yet (there is no LICENSE file): the document must
  # not invent one. Turn this back on when a licence is added to info.license.
  info-license: off
  # GET /openapi.json, /metrics, /livez and /readyz take no input and have no client
  # error to describe. Every /v1 operation does, and tests/api/openapi_test.cc checks that
  # each of them lists at least one 4xx response instead.
  operation-4xx-response: off
# Lint runs in CI and offline: send no usage data.
telemetry: off
