#!/usr/bin/env bash
# Runs every benchmark suite (tests/bench/<area>/run.sh BUILD_DIR); each writes BUILD_DIR/bench/<area>.json.
set -uo pipefail
build="${1:-build}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mkdir -p "$build/bench"
status=0
for suite in "$root"/tests/bench/*/run.sh; do
  [ -e "$suite" ] || continue
  echo "bench: $(basename "$(dirname "$suite")")"
  bash "$suite" "$(cd "$build" && pwd)" || status=1
done
exit $status
