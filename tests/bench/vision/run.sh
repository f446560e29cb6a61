#!/usr/bin/env bash
# Runs bench_vision, writes BUILD_DIR/bench/vision.json and prints the equal-recall ratios (ratios.py).
# Usage: run.sh BUILD_DIR_ABS [extra benchmark flags]
set -euo pipefail
build="${1:?usage: run.sh BUILD_DIR}"
shift || true
mkdir -p "$build/bench"
"$build/bin/bench_vision" --benchmark_out="$build/bench/vision.json" --benchmark_out_format=json "$@"
python3 "$(dirname "${BASH_SOURCE[0]}")/ratios.py" "$build/bench/vision.json"
