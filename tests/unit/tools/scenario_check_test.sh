#!/usr/bin/env bash
# daisy-scenario-check: every shipped scenario is valid; a bad one ends the process non-zero with one
# message naming the file, the field path and the problem.
set -uo pipefail
tool="$1"
scenarios="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
failures=0
check() { if [ "$1" != "$2" ]; then echo "FAIL: $3: expected [$2], got [$1]"; failures=$((failures + 1)); fi; }

"$tool" "$scenarios"/*.json > "$tmp/out" 2>&1
check "$?" 0 "shipped scenarios"

sed 's/"fx": *[0-9.]*/"fx": -5/' "$scenarios/aisle-a.json" > "$tmp/bad-fx.json"
"$tool" "$tmp/bad-fx.json" > "$tmp/out" 2> "$tmp/err"
check "$?" 1 "negative focal length exit status"
check "$(cat "$tmp/err")" "$tmp/bad-fx.json: vehicles[0].cameras[0].intrinsics.fx: must be > 0" "negative focal length message"

printf '{"name": "x", "targets": [], "vehicles": [], "colour_of_sky": 1}' > "$tmp/unknown.json"
"$tool" "$tmp/unknown.json" > "$tmp/out" 2> "$tmp/err"
check "$?" 1 "unknown field exit status"
grep -q "^$tmp/unknown.json: colour_of_sky: " "$tmp/err" || { echo "FAIL: unknown field message: $(cat "$tmp/err")"; failures=$((failures + 1)); }

"$tool" "$tmp/missing.json" > "$tmp/out" 2> "$tmp/err"
check "$?" 1 "missing file exit status"

"$tool" > "$tmp/out" 2>&1
check "$?" 2 "no arguments exit status"

if [ "$failures" -eq 0 ]; then echo "scenario_check: all checks passed"; fi
exit "$failures"
