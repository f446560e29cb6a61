#!/usr/bin/env bash
# Transport benchmark: reliable ping-pong between two processes on loopback, for each backend,
# through daisy's API and the raw vendor API (same configuration), plus Cyclone's ddsperf as the
# outside baseline. Writes BUILD_DIR/bench/transport.json: an array of rows
#   {"backend", "path": "daisy"|"raw"|"ddsperf", "size", "p50_us", "p99_us", "samples_per_s"}
# (medians over DAISY_BENCH_ROUNDS rounds, default 6) with round-trip figures (ddsperf prints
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

# Each round runs one process pair per backend that carries both paths (a participant each, on one
# domain, each path on its own topics): their measured round trips alternate in blocks within the
# pair, so both meet the same moments of a shared machine and the same process start-up (one pair's
# latency stays within a few per cent while it runs, but differs by up to +-15% from the next pair's
# at the large sizes). On one domain, Cyclone's two participants share the process's one domain
# object, as ddsperf's single participant has it (a second domain object cost about 6% at 307,200 B).
# Rounds alternate which path comes first (the first participant of a pair was up to 10% slower at
# 2.7 MB), so an even number of rounds treats both alike; each row of the JSON is the median over
# the rounds.
rounds="${DAISY_BENCH_ROUNDS:-6}"
for round in $(seq "$rounds"); do
domain=50
paths="daisy,raw"
[ $((round % 2)) -eq 0 ] && paths="raw,daisy"
for backend in fastdds cyclonedds; do
  domain=$((domain + 2))
  "$bench" --role pong --path "$paths" --dds "$backend" --domain "$domain" --timeout-s 240 \
    >"$work/pong.out" 2>"$work/pong.err" &
  pong=$!
  pids+=("$pong")
  if ! "$bench" --role ping --path "$paths" --dds "$backend" --domain "$domain" --sizes "$sizes" \
       --timeout-s 240 >>"$work/rows.$round.jsonl" 2>"$work/ping.err"; then
    echo "transport bench: $backend failed:" >&2
    cat "$work/ping.err" >&2
  fi
  wait "$pong" || true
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
    python3 - "$size" "$work/ddsperf.out" >>"$work/rows.$round.jsonl" <<'PY'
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

python3 - "$out" "$work"/rows.*.jsonl <<'PY'
import json, statistics, sys
out, round_files = sys.argv[1], sys.argv[2:]
per_round = []  # {(backend, path, size): row} for each round
for name in round_files:
    rs = {}
    for line in open(name):
        if line.strip():
            r = json.loads(line)
            rs[(r["backend"], r["path"], r["size"])] = r
    per_round.append(rs)
keys = sorted(set().union(*per_round))
rows = [{"backend": b, "path": p, "size": s,
         **{k: round(statistics.median(rs[(b, p, s)][k] for rs in per_round if (b, p, s) in rs), 1)
            for k in ("p50_us", "p99_us", "samples_per_s")}} for (b, p, s) in keys]
json.dump(rows, open(out, "w"), indent=1)
by = {(r["backend"], r["path"], r["size"]): r for r in rows}
print("transport bench: %d rows (medians of %d rounds) -> %s" % (len(rows), len(per_round), out))
print("%-11s %9s %12s %12s %12s %12s" % ("backend", "size", "daisy p50", "raw p50", "overhead", "ddsperf p50"))
for backend in ("fastdds", "cyclonedds"):
    for size in sorted({r["size"] for r in rows}):
        d, r = by.get((backend, "daisy", size)), by.get((backend, "raw", size))
        p = by.get(("cyclonedds", "ddsperf", size))
        if d and r:
            print("%-11s %9d %12.1f %12.1f %11.1f%% %12s" % (backend, size, d["p50_us"], r["p50_us"],
                  100.0 * (d["p50_us"] / r["p50_us"] - 1.0), "%.1f" % p["p50_us"] if p else "-"))

def overheads(table, size):
    return [100.0 * (table[(b, "daisy", size)]["p50_us"] / table[(b, "raw", size)]["p50_us"] - 1.0)
            for b in ("fastdds", "cyclonedds") if (b, "daisy", size) in table and (b, "raw", size) in table]

def beats_ddsperf(table, size):
    p = table.get(("cyclonedds", "ddsperf", size))
    best = min((table[(b, "daisy", size)]["p50_us"], b) for b in ("fastdds", "cyclonedds") if (b, "daisy", size) in table)
    return p, best

# The goals, on the medians: daisy adds at most 10% to the raw vendor p50 at every size; for
# >= 307,200 B the better backend (through daisy) has a p50 below ddsperf's. How many single rounds
# meet each goal shows how far it is from this machine's noise.
for size in sorted({r["size"] for r in rows}):
    over = overheads(by, size)
    rounds_met = sum(1 for rs in per_round if overheads(rs, size) and max(overheads(rs, size)) <= 10.0)
    line = "goal %9d B: overhead %s (<= 10%%: %s, %d of %d rounds)" % (
        size, " / ".join("%.1f%%" % o for o in over), "met" if over and max(over) <= 10.0 else "NOT met",
        rounds_met, len(per_round))
    p, best = beats_ddsperf(by, size)
    if size >= 307200 and p:
        wins = 0
        for rs in per_round:
            rp, rbest = beats_ddsperf(rs, size)
            wins += 1 if rp and rbest[0] < rp["p50_us"] else 0
        line += "; better backend %s %.1f us vs ddsperf %.1f us: %.2fx (%s, %d of %d rounds)" % (
            best[1], best[0], p["p50_us"], p["p50_us"] / best[0], "met" if best[0] < p["p50_us"] else "NOT met",
            wins, len(per_round))
    print(line)
PY
