#!/usr/bin/env bash
# Transport benchmark: reliable ping-pong between two processes on loopback, for each backend,
# through daisy's API and the raw vendor API (same configuration), plus Cyclone's ddsperf as the
# outside baseline. Writes BUILD_DIR/bench/transport.json: an array of rows
#   {"backend", "path": "daisy"|"raw"|"ddsperf", "size", "p50_us", "p99_us", "samples_per_s"}
# (medians over DAISY_BENCH_ROUNDS rounds, default 5) with round-trip figures (ddsperf prints
# half round trips: doubled here). For ddsperf, samples_per_s is its ping-pong rate (round trips
# per second); for daisy/raw it is the echo throughput of a pipelined burst.
set -euo pipefail
build="$(cd "${1:?usage: run.sh BUILD_DIR}" && pwd)"
bench="$build/bin/transport_bench"
out="$build/bench/transport.json"
sizes="64,4096,307200,921600,2764800"
mkdir -p "$build/bench"
[ -x "$bench" ] || { echo "transport bench: $bench not built" >&2; exit 1; }
work="$(mktemp -d)"
pids=()
cleanup() {
  for pid in "${pids[@]:-}"; do [ -n "$pid" ] && kill "$pid" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT

# Rounds interleave daisy and raw (and ddsperf) so that a noisy stretch of a shared machine hits
# every path alike; each row of the JSON is the median over the rounds.
rounds="${DAISY_BENCH_ROUNDS:-5}"
for round in $(seq "$rounds"); do
domain=50
for backend in fastdds cyclonedds; do
  for path in daisy raw; do
    domain=$((domain + 1))
    "$bench" --role pong --path "$path" --dds "$backend" --domain "$domain" --timeout-s 240 \
      >"$work/pong.out" 2>"$work/pong.err" &
    pong=$!
    pids+=("$pong")
    if ! "$bench" --role ping --path "$path" --dds "$backend" --domain "$domain" --sizes "$sizes" \
         --timeout-s 240 >>"$work/rows.jsonl" 2>"$work/ping.err"; then
      echo "transport bench: $backend/$path failed:" >&2
      cat "$work/ping.err" >&2
    fi
    wait "$pong" || true
  done
done
# ddsperf, same loopback configuration as daisy's Cyclone participants (large-sample profile).
cat >"$work/cyclone.xml" <<'XML'
<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>
<AllowMulticast>false</AllowMulticast><MaxMessageSize>65500B</MaxMessageSize><FragmentSize>62000B</FragmentSize>
<MaxRexmitMessageSize>65500B</MaxRexmitMessageSize></General>
<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
<Peers><Peer address="127.0.0.1"/></Peers></Discovery><Sizing><ReceiveBufferSize>16MiB</ReceiveBufferSize></Sizing>
<Internal><SocketReceiveBufferSize min="default" max="4194304B"/><SocketSendBufferSize min="default" max="4194304B"/>
<Watermarks><WhcHigh>16MB</WhcHigh></Watermarks></Internal></Domain></CycloneDDS>
XML
if command -v ddsperf >/dev/null; then
  export CYCLONEDDS_URI="file://$work/cyclone.xml"
  domain=59
  for size in ${sizes//,/ }; do
    ddsperf -D 5 -i "$domain" pong >/dev/null 2>&1 &
    pong=$!
    pids+=("$pong")
    # ddsperf's KS topic needs size >= 12; it prints one line per second: use the last.
    ddsperf -D 4 -i "$domain" ping size "$size" >"$work/ddsperf.out" 2>&1 || true
    wait "$pong" || true
    python3 - "$size" "$work/ddsperf.out" >>"$work/rows.jsonl" <<'PY'
import json, re, sys
size, path = int(sys.argv[1]), sys.argv[2]
rows = [l for l in open(path) if re.search(r" size \d+ mean ", l)]
if rows:
    line = rows[-1]
    def us(key):
        return float(re.search(key + r" ([0-9.]+)us", line).group(1))
    cnt = int(re.search(r" cnt (\d+)", line).group(1))
    print(json.dumps({"backend": "cyclonedds", "path": "ddsperf", "size": size,
                      "p50_us": round(2 * us("50%"), 1), "p99_us": round(2 * us("99%"), 1),
                      "samples_per_s": float(cnt)}))
PY
  done
fi
done

python3 - "$work/rows.jsonl" "$out" "$rounds" <<'PY'
import json, statistics, sys
runs = {}
for line in open(sys.argv[1]):
    if line.strip():
        r = json.loads(line)
        runs.setdefault((r["backend"], r["path"], r["size"]), []).append(r)
rows = []
for (backend, path, size), rs in sorted(runs.items()):
    rows.append({"backend": backend, "path": path, "size": size,
                 **{k: round(statistics.median(r[k] for r in rs), 1) for k in ("p50_us", "p99_us", "samples_per_s")}})
json.dump(rows, open(sys.argv[2], "w"), indent=1)
by = {(r["backend"], r["path"], r["size"]): r for r in rows}
print("transport bench: %d rows (medians of %s rounds) -> %s" % (len(rows), sys.argv[3], sys.argv[2]))
print("%-11s %9s %12s %12s %12s %12s" % ("backend", "size", "daisy p50", "raw p50", "overhead", "ddsperf p50"))
for backend in ("fastdds", "cyclonedds"):
    for size in sorted({r["size"] for r in rows}):
        d, r = by.get((backend, "daisy", size)), by.get((backend, "raw", size))
        p = by.get(("cyclonedds", "ddsperf", size))
        if d and r:
            print("%-11s %9d %12.1f %12.1f %11.1f%% %12s" % (backend, size, d["p50_us"], r["p50_us"],
                  100.0 * (d["p50_us"] / r["p50_us"] - 1.0), "%.1f" % p["p50_us"] if p else "-"))
# The goals: daisy adds at most 10% to the raw vendor p50 at every size; for >= 307,200 B the
# better backend (through daisy) has a p50 below ddsperf's.
for size in sorted({r["size"] for r in rows}):
    over = [100.0 * (by[(b, "daisy", size)]["p50_us"] / by[(b, "raw", size)]["p50_us"] - 1.0)
            for b in ("fastdds", "cyclonedds") if (b, "daisy", size) in by and (b, "raw", size) in by]
    line = "goal %9d B: overhead %s (<= 10%%: %s)" % (size, " / ".join("%.1f%%" % o for o in over),
                                                      "met" if over and max(over) <= 10.0 else "NOT met")
    p = by.get(("cyclonedds", "ddsperf", size))
    best = min((by[(b, "daisy", size)]["p50_us"], b) for b in ("fastdds", "cyclonedds") if (b, "daisy", size) in by)
    if size >= 307200 and p:
        line += "; better backend %s %.1f us vs ddsperf %.1f us: %.2fx (%s)" % (
            best[1], best[0], p["p50_us"], p["p50_us"] / best[0], "met" if best[0] < p["p50_us"] else "NOT met")
    print(line)
PY
