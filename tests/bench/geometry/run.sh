#!/usr/bin/env bash
# Geometry benchmarks beside OpenCV; JSON to BUILD_DIR/bench/geometry.json.
set -euo pipefail
build="$1"
"$build/bench-bin/bench_geometry" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_out="$build/bench/geometry.json" --benchmark_out_format=json
python3 "$(dirname "${BASH_SOURCE[0]}")/ratios.py" "$build/bench/geometry.json"
