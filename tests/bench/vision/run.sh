#!/usr/bin/env bash
# Runs bench_vision and writes BUILD_DIR/bench/vision.json. Usage: run.sh BUILD_DIR_ABS [extra benchmark flags]
set -euo pipefail
build="${1:?usage: run.sh BUILD_DIR}"
shift || true
mkdir -p "$build/bench"
"$build/bin/bench_vision" --benchmark_out="$build/bench/vision.json" --benchmark_out_format=json "$@"
