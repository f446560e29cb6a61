#!/usr/bin/env bash
# The main demo: every service as its own process over DDS on a free domain, the greenhouse aisle
# scenario, a summary and the JSON report in <build>/demo-report.json. Extra arguments go to `daisy demo`.
# The greenhouse paper's section 4 experiment is `make paper-experiment` (build/bin/daisy-paper-experiment).
set -euo pipefail
build="${1:-build}"
shift || true
exec "$build/bin/daisy" demo greenhouse --report "$build/demo-report.json" "$@"
