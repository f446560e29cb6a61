#!/usr/bin/env bash
# The main demo. Until the services exist it reproduces the greenhouse paper's experiment (section 4).
set -euo pipefail
build="${1:-build}"
exec "$build/bin/daisy-paper-experiment"
