#!/usr/bin/env bash
# `daisy health` against real services on loopback (DDS domains 170-171): a simulator that publishes
# is working (exit 0), a fusion service with no input is not (exit 1, says why), a name nobody uses
# times out (exit 1), both vendors; a missing SERVICE is a usage error (exit 2).
set -uo pipefail
bin="$1"
scenario="$2"
tmp="$(mktemp -d)"
pids=()
cleanup() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done; wait 2>/dev/null; rm -rf "$tmp"; }
trap cleanup EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
ok() { echo "ok   $*"; }

domain=170
for dds in fastdds cyclonedds; do
  common=(--scenario "$scenario" --dds "$dds" --domain "$domain" --loopback --heartbeat-period 0.5)
  "$bin/daisy-sim" "${common[@]}" --instance sim > "$tmp/sim-$dds.log" 2>&1 &
  pids+=($!)
  "$bin/daisy-fusion" "${common[@]}" --instance fusion/wmr1 --vehicle wmr1 > "$tmp/fusion-$dds.log" 2>&1 &
  pids+=($!)
  health=("$bin/daisy" health --dds "$dds" --domain "$domain" --loopback --window 1)
  # The verdict, without the one line Fast DDS participants log where /dev/shm is too small for
  # shared memory (a container's default 64 MB).
  verdict() { grep -v '^daisy transport: Fast DDS without shared memory' <<<"$1"; }

  out="$("${health[@]}" sim 2>&1)"; rc=$?; out="$(verdict "$out")"
  [ "$rc" -eq 0 ] && [[ "$out" == "sim: working (published."* ]] && ok "$dds: $out" || fail "$dds: sim: exit $rc: $out"
  out="$("${health[@]}" fusion/wmr1 2>&1)"; rc=$?; out="$(verdict "$out")"
  [ "$rc" -eq 1 ] && [[ "$out" == "fusion/wmr1: took no input and published nothing in "* ]] && ok "$dds: $out" ||
    fail "$dds: fusion without input: exit $rc: $out"
  out="$("${health[@]}" nobody --timeout 2 2>&1)"; rc=$?; out="$(verdict "$out")"
  [ "$rc" -eq 1 ] && [ "$out" = "nobody: no heartbeat within 2.0 s" ] && ok "$dds: $out" || fail "$dds: nobody: exit $rc: $out"

  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
  wait 2>/dev/null
  pids=()
  domain=$((domain + 1))
done
"$bin/daisy" health > /dev/null 2>&1; rc=$?
[ "$rc" -eq 2 ] && ok "no SERVICE: usage error" || fail "no SERVICE: exit $rc"

echo "$failures failure(s)"
[ "$failures" -eq 0 ]
