#!/usr/bin/env bash
# The fleet map at scale: the merge in one process (bench_map merge), then a late joiner on loopback for
# each backend: a process publishes every record (one writer per source), and a second process, started
# once the first is ready, times how long until it holds them all and checks its fused-map digest against
# the publisher's; three joiners in turn, the median counts. Writes BUILD_DIR/bench/map.json and prints the
# figures beside the goals.
set -euo pipefail
build="$(cd "${1:?usage: run.sh BUILD_DIR}" && pwd)"
bench="$build/bench-bin/bench_map"
out="$build/bench/map.json"
mkdir -p "$build/bench"
[ -x "$bench" ] || { echo "map bench: $bench not built" >&2; exit 1; }
work="$(mktemp -d)"
serve_pid=""
cleanup() {
  [ -n "$serve_pid" ] && kill "$serve_pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

"$bench" merge >"$work/merge.json"
domain=162
for backend in fastdds cyclonedds; do
  mkfifo "$work/hold.$backend"
  "$bench" serve --dds "$backend" --domain "$domain" <"$work/hold.$backend" >"$work/serve.$backend" 2>&1 &
  serve_pid=$!
  exec 3>"$work/hold.$backend"  # the publisher runs until this closes
  for _ in $(seq 600); do
    grep -q '^ready' "$work/serve.$backend" && break
    sleep 0.1
  done
  read -r _ records digest <"$work/serve.$backend"
  for round in 1 2 3; do
    "$bench" join --dds "$backend" --domain "$domain" --expect "$records" --timeout-s 60 >"$work/join.$backend.$round" || true
  done
  exec 3>&-
  wait "$serve_pid" || true
  serve_pid=""
  python3 - "$digest" "$work/join.$backend".* >"$work/joined.$backend" <<'PY'
import json, statistics, sys
digest, rounds = sys.argv[1], [json.load(open(f)) for f in sys.argv[2:]]
times = [r["seconds_to_all"] if r["seconds_to_all"] >= 0 else float("inf") for r in rounds]
row = dict(rounds[0])
row["seconds_to_all"] = statistics.median(times)
row["seconds_to_all_rounds"] = times
row["records"] = min(r["records"] for r in rounds)
row["publisher_digest"] = digest
row["digests_equal"] = all(r["digest"] == digest for r in rounds)
print(json.dumps(row))
PY
  domain=$((domain + 1))
done

python3 - "$out" "$work/merge.json" "$work"/joined.* <<'PY'
import json, sys
out, merge_file, joins = sys.argv[1], sys.argv[2], sys.argv[3:]
merge = json.load(open(merge_file))
late = [json.load(open(f)) for f in joins]
json.dump({"merge": merge, "late_joiner": late}, open(out, "w"), indent=1)
crowded = [k for k in merge if k.startswith("insert_into_target_of_")][0]
print("map bench -> %s" % out)
print("  %d targets from %d sources, %d records (%d in conflict): built in %.2f s" % (
    merge["targets"], merge["sources"], merge["records"], merge["conflicts"], merge["build_s"]))
def goal(ok):
    return "met" if ok else "NOT met"
p99 = merge["insert_us"]["p99"]
print("  merge one record: p50 %.1f us, p99 %.1f us (goal p99 <= 50 us: %s)" % (merge["insert_us"]["p50"], p99, goal(p99 <= 50)))
print("  merge one record into a target every source holds: p50 %.1f us, p99 %.1f us" % (
    merge[crowded]["p50"], merge[crowded]["p99"]))
print("  digest of the whole map: p99 %.3f us (kept by every insert; a walk of every target %.2f ms) (goal <= 20 ms: %s)" % (
    merge["digest_us"]["p99"], merge["digest_walk_ms"], goal(merge["digest_us"]["p99"] <= 20000)))
print("  heap per target: %.0f B (%.0f B per record)" % (merge["heap_bytes_per_target"], merge["heap_bytes_per_record"]))
for row in late:
    t = row["seconds_to_all"]
    print("  late joiner on %s: %d of %d records in %.2f s, median of %s (goal <= 2 s: %s), digest %s the publisher's" % (
        row["dds"], row["records"], row["expected"], t, " ".join("%.2f" % x for x in row["seconds_to_all_rounds"]),
        goal(0 <= t <= 2.0), "equal to" if row["digests_equal"] else "NOT equal to"))
PY
