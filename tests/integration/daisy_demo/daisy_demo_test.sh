#!/usr/bin/env bash
# `daisy demo` supervision with fake services (bash scripts that sleep, tagged so they can be found):
# the run ends when the simulator ends, a service that dies makes the exit code non-zero and is named
# in the report, SIGINT and kill -9 of daisy leave no process behind. DDS domains 172-175 (loopback).
set -uo pipefail
daisy="$1"
scenario="$2"
tmp="$(mktemp -d)"
tag="daisyfake$$"
cleanup() { for p in $(pgrep -f "$tag"); do kill -KILL "$p" 2>/dev/null; done; rm -rf "$tmp"; }
trap cleanup EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

make_bin() {  # make_bin DIR SIM_BODY FUSION_BODY
  mkdir -p "$1"
  for s in camera feature homography; do
    printf '#!/usr/bin/env bash\nexec -a %s-%s sleep 1000\n' "$tag" "$s" > "$1/daisy-$s"
  done
  printf '#!/usr/bin/env bash\n%s\n' "$2" > "$1/daisy-sim"
  printf '#!/usr/bin/env bash\n%s\n' "$3" > "$1/daisy-fusion"
  chmod +x "$1"/daisy-*
}
alive() { pgrep -f "$tag" | wc -l; }
wait_gone() {  # wait_gone SECONDS
  for _ in $(seq 1 $(( $1 * 10 ))); do [ "$(alive)" -eq 0 ] && return 0; sleep 0.1; done
  return 1
}

# 1. The run ends when the simulator exits 0; report written; nothing left; temp run dir removed.
make_bin "$tmp/ok" "sleep 1; exit 0" "exec -a $tag-fusion sleep 1000"
"$daisy" demo greenhouse --scenario "$scenario" --bin-dir "$tmp/ok" --domain 172 --startup-timeout 0.5 \
  --report "$tmp/ok.json" > "$tmp/ok.out" 2> "$tmp/ok.err"
rc=$?
[ "$rc" -eq 0 ] || fail "normal end: exit code $rc: $(cat "$tmp/ok.err")"
python3 - "$tmp/ok.json" <<'PY' || fail "normal end: report shape"
import json, sys
r = json.load(open(sys.argv[1]))
for key in ("scenario", "dds", "poses", "targets", "uav", "latency_ms", "summary"):
    assert key in r, key
assert r["scenario"] == "greenhouse-aisle" and r["dds"] == "fastdds"
assert r["summary"]["domain"] == 172
assert r["summary"]["services_died"] == []
names = sorted(s["name"] for s in r["summary"]["services"])
assert names == ["camera/wmr1-fwd", "camera/wmr1-rev", "feature/wmr1-fwd", "feature/wmr1-rev",
                 "fusion/wmr1", "homography/wmr1", "sim"], names
PY
grep -q "none died" "$tmp/ok.out" || fail "normal end: summary: $(cat "$tmp/ok.out")"
[ "$(alive)" -eq 0 ] || fail "normal end: $(alive) fake services left"
run_dir=$(grep -o '/tmp/daisy-demo-[A-Za-z0-9]*' "$tmp/ok.err" | head -1)
[ -n "$run_dir" ] && [ ! -e "$run_dir" ] || fail "normal end: temporary run directory '$run_dir' left behind"

# 2. A service that dies: exit code 1, named in the summary and the report, its log tail printed.
make_bin "$tmp/dies" "sleep 3; exit 0" "echo 'fusion: something broke' >&2; sleep 0.5; exit 3"
"$daisy" demo greenhouse --scenario "$scenario" --bin-dir "$tmp/dies" --domain 173 --startup-timeout 0.5 \
  --report "$tmp/dies.json" > "$tmp/dies.out" 2> "$tmp/dies.err"
rc=$?
[ "$rc" -eq 1 ] || fail "died: exit code $rc"
grep -q "died: fusion/wmr1 (exit 3)" "$tmp/dies.out" || fail "died: summary: $(cat "$tmp/dies.out")"
grep -q "fusion: something broke" "$tmp/dies.err" || fail "died: log tail not shown"
python3 -c "import json,sys; r=json.load(open(sys.argv[1])); assert r['summary']['services_died']==['fusion/wmr1']" \
  "$tmp/dies.json" || fail "died: report"
[ "$(alive)" -eq 0 ] || fail "died: $(alive) fake services left"
rm -rf $(grep -o '/tmp/daisy-demo-[A-Za-z0-9]*' "$tmp/dies.err" | sort -u)

# 3. SIGINT: every child stopped, summary printed, exit 130.
make_bin "$tmp/int" "exec -a $tag-sim sleep 1000" "exec -a $tag-fusion sleep 1000"
"$daisy" demo greenhouse --scenario "$scenario" --bin-dir "$tmp/int" --domain 174 --startup-timeout 0.5 \
  > "$tmp/int.out" 2> "$tmp/int.err" &
pid=$!
for _ in $(seq 1 100); do [ "$(alive)" -ge 7 ] && break; sleep 0.1; done
[ "$(alive)" -ge 7 ] || fail "sigint: only $(alive) of 7 fake services started"
kill -INT "$pid"
wait "$pid"
rc=$?
[ "$rc" -eq 130 ] || fail "sigint: exit code $rc"
grep -q "^services: 7" "$tmp/int.out" || fail "sigint: no summary: $(cat "$tmp/int.out")"
wait_gone 3 || fail "sigint: $(alive) fake services left"

# 4. kill -9 of daisy: PR_SET_PDEATHSIG takes every child with it.
"$daisy" demo greenhouse --scenario "$scenario" --bin-dir "$tmp/int" --domain 175 --startup-timeout 0.5 \
  > "$tmp/kill.out" 2> "$tmp/kill.err" &
pid=$!
for _ in $(seq 1 100); do [ "$(alive)" -ge 7 ] && break; sleep 0.1; done
[ "$(alive)" -ge 7 ] || fail "kill -9: only $(alive) of 7 fake services started"
kill -KILL "$pid"
wait "$pid" 2>/dev/null
wait_gone 2 || fail "kill -9: $(alive) fake services outlived daisy"
rm -rf $(grep -o '/tmp/daisy-demo-[A-Za-z0-9]*' "$tmp/kill.err" | sort -u)

if [ "$failures" -eq 0 ]; then echo "daisy_demo: all checks passed"; fi
exit "$failures"
