#!/usr/bin/env bash
# Pipeline benchmark: latency image stamp -> pose with one robot's two cameras at 30 Hz, the
# fleet's feature drop rate at 10 Hz, the highest fleet camera rate with <= 1% drops, and the same
# stages in one process (no DDS) as the baseline. Writes BUILD_DIR/bench/pipeline.json.
# Usage: run.sh BUILD_DIR_ABS [bench.py options, e.g. --quick]
set -euo pipefail
build="$(cd "${1:?usage: run.sh BUILD_DIR}" && pwd)"
shift || true
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
mkdir -p "$build/bench"
exec python3 -B "$here/bench.py" --build "$build" --out "$build/bench/pipeline.json" "$@"
