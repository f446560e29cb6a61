#!/usr/bin/env bash
# Homography service core: process() of one frame; JSON to BUILD_DIR/bench/homography.json.
set -euo pipefail
build="$1"
"$build/bench-bin/bench_homography" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_out="$build/bench/homography.json" --benchmark_out_format=json
