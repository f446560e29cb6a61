#!/usr/bin/env python3
"""Pipeline benchmark: real service processes on DDS loopback (tests/integration/pipeline/pipeline.py),
observed by pipeline_probe, against the same stages run in one process (pipeline_stages_bench).

Rows of the JSON written to --out:
  baseline          per-stage time in one process: render, detect, homography, fusion, and their sum
  latency/<dds>     greenhouse-aisle (two cameras at the scenario's 30 Hz): latency image stamp -> pose
                    received by the probe, p50/p99/max (ms); frame loss; fusion's own stamp -> publish
  fleet/<rate>      greenhouse-fleet (six cameras) at <rate> Hz: feature drop rate (frames the feature
                    services received but dropped, from their heartbeats), frame loss (frames that never
                    became features, from the sequence numbers of daisy/features), latency
  sustained_fleet_rate_hz   the highest fleet rate tried (in increasing order, stopping at the first
                    failure) whose feature drop rate is <= 1%; ..._no_frame_loss: also frame loss <= 1%
  dds_overhead      latency p50 end to end / in-process stage sum p50
  mothership/<dds>  the mothership scenario (three drones, one camera at 30 Hz, closed loop): latency image
                    stamp -> velocity command received, p50/p99 (ms), from `daisy demo mothership`'s report,
                    and its ratio to mothership_baseline: the same stages in one process
                    (mothership_stages_bench: render, detect, homographies, errors, commands in sequence)
Domains 200-219.
"""
import argparse
import collections
import json
import os
import platform
import subprocess
import sys
import tempfile
import time

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.abspath(os.path.join(here, "..", "..", ".."))
sys.path.insert(0, os.path.join(root, "tests", "integration", "pipeline"))
import pipeline as pl  # noqa: E402


def scenario_at_rate(path, rate_hz, work):
    s = pl.load_scenario(path)
    for v in s["vehicles"]:
        for c in v["cameras"]:
            c["rate_hz"] = rate_hz
    out = os.path.join(work, "%s-%ghz.json" % (s["name"], rate_hz))
    with open(out, "w") as f:
        json.dump(s, f)
    return out


def counters_delta(first, last, prefix):
    a = first["counters"] if first else {}
    b = last["counters"] if last else {}
    return {k: v - a.get(k, 0) for k, v in b.items() if k.startswith(prefix)}


def run_pipeline(build, scenario_path, dds, domain, duration_s, warmup_s, work):
    """Runs every service of the scenario for warmup_s + duration_s; statistics over the last duration_s."""
    probe = pl.Probe(build, "fastdds" if dds == "mixed" else dds, domain, work,
                     topics="pose,heartbeat,features").start()
    pipe = pl.Pipeline(build, scenario_path, dds, domain, work, log_level="warn",
                       extra={"sim": ["--duration", str(warmup_s + duration_s + 5)]})
    pipe.start()
    try:
        first_pose = probe.wait_for(lambda e: e["e"] == "pose", 30)
        if first_pose is None:
            return {"error": "no pose within 30 s", "dead": pipe.dead()}
        time.sleep(warmup_s)
        t0 = pl.now_ns()
        time.sleep(duration_s)
        t1 = pl.now_ns()
        time.sleep(1.2)   # the heartbeats that close the window
        dead = pipe.dead()
    finally:
        pipe.stop()
        probe.stop()
    events = probe.snapshot()
    # The primary estimator's poses (source fusion/<vehicle>); fusion also publishes each estimator's own.
    primary = {pl.fnv1a64("fusion/" + v["id"]) for v in pl.load_scenario(scenario_path)["vehicles"]}
    poses = [e for e in events if e["e"] == "pose" and t0 <= e["stamp_ns"] < t1 and e["source_id"] in primary]
    lat = [(e["recv_ns"] - e["stamp_ns"]) / 1e6 for e in poses]
    feats = [e for e in events if e["e"] == "features" and t0 <= e["stamp_ns"] < t1]
    by_camera = collections.defaultdict(list)
    for e in feats:
        by_camera[e["camera_id"]].append(e["seq"])
    cameras = {}
    scenario = pl.load_scenario(scenario_path)
    names = {pl.fnv1a64(c["id"]): (c["id"], c["rate_hz"]) for v in scenario["vehicles"] for c in v["cameras"]}
    total_expected = total_got = 0
    for cid, (name, rate) in names.items():
        seqs = sorted(set(by_camera.get(cid, [])))
        expected = int(round(duration_s * rate))
        got = len(seqs)
        # Sequence numbers the camera gave out inside the window but that never became features.
        span = seqs[-1] - seqs[0] + 1 if seqs else 0
        cameras[name] = {"features": got, "expected_frames": expected, "seq_span": span,
                         "seq_gaps": span - got}
        total_expected += expected
        total_got += got
    # Feature services' own drops, from their heartbeats (dropped.* against received.frames).
    feature_pids = {p.pid for k, p in pipe.procs.items() if k.startswith("feature:")}
    hb = [e for e in events if e["e"] == "heartbeat" and e["pid"] in feature_pids]
    received = dropped = 0
    drop_reasons = collections.Counter()
    for pid in feature_pids:
        mine = [e for e in hb if e["pid"] == pid]
        before = [e for e in mine if e["recv_ns"] <= t0]
        after = [e for e in mine if e["recv_ns"] >= t1]
        if not before or not after:
            continue
        d = counters_delta(before[-1], after[0], "")
        received += d.get("received.frames", 0)
        for k, v in d.items():
            if k.startswith("dropped.") and v > 0:
                dropped += v
                drop_reasons[k] += v
    # Inside the services (their heartbeats): stamp -> features (feature) and stamp -> pose (fusion), mean ms.
    def mean_from(prefix, total, count):
        pids = {p.pid for k, p in pipe.procs.items() if k.startswith(prefix)}
        tot = cnt = 0
        for pid in pids:
            mine = [e for e in events if e["e"] == "heartbeat" and e["pid"] == pid]
            before = [e for e in mine if e["recv_ns"] <= t0]
            after = [e for e in mine if e["recv_ns"] >= t1]
            if before and after:
                d = counters_delta(before[-1], after[0], "")
                tot += d.get(total, 0)
                cnt += d.get(count, 0)
        return tot / cnt / 1000.0 if cnt else None
    def counters_sum(prefix):
        pids = {p.pid for k, p in pipe.procs.items() if k.startswith(prefix)}
        total = collections.Counter()
        for pid in pids:
            mine = [e for e in events if e["e"] == "heartbeat" and e["pid"] == pid]
            before = [e for e in mine if e["recv_ns"] <= t0]
            after = [e for e in mine if e["recv_ns"] >= t1]
            if before and after:
                total.update({k: v for k, v in counters_delta(before[-1], after[0], "").items() if v})
        return {k: v for k, v in total.items() if k.startswith(("dropped", "published", "late"))}
    upstream = {"camera": counters_sum("camera:"), "sim": counters_sum("sim")}
    inside = {"stamp_to_features_mean_ms": mean_from("feature:", "latency_us.stamp_to_features_total", "processed.frames"),
              "stamp_to_pose_mean_ms": mean_from("fusion:", "latency_us.stamp_to_pose_total", "processed.instants")}
    row = {
        "dds": dds, "duration_s": duration_s, "poses": len(poses),
        "latency_ms": {"p50": pl.percentile(lat, 50), "p99": pl.percentile(lat, 99), "max": max(lat) if lat else None},
        "frames_expected": total_expected, "features_received": total_got,
        "frame_loss": 1.0 - total_got / total_expected if total_expected else None,
        "feature_frames_received": received, "feature_frames_dropped": dropped,
        "feature_drop_rate": dropped / received if received else None,
        "feature_drop_reasons": dict(drop_reasons), "cameras": cameras, "inside_services": inside,
        "upstream_counters": upstream,
        "dead_processes": [(n, c) for n, c, _ in dead],
    }
    return row


def run_mothership(build, dds, domain, duration_s, work):
    """`daisy demo mothership` for duration_s simulated seconds: the command latency of its report."""
    report_path = os.path.join(work, "mothership-%s.json" % dds)
    scenario = os.path.join(root, "deploy", "scenarios", "mothership.json")
    run = subprocess.run([os.path.join(build, "bin", "daisy"), "demo", "mothership", "--scenario", scenario, "--dds", dds,
                          "--domain", str(domain), "--duration", str(duration_s), "--report", report_path],
                         capture_output=True, text=True, timeout=duration_s + 120)
    if run.returncode != 0:
        return {"error": run.stderr[-500:]}
    summary = json.load(open(report_path))["uav_summary"]
    return {"dds": dds, "duration_s": duration_s, "command_latency_ms": summary["command_latency_ms"],
            "commands": summary["commands"], "holds": summary["holds"],
            "drones": [{k: d.get(k) for k in ("uav", "converged_t", "final_position_error_m")} for d in summary["drones"]]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--duration-s", type=float, default=15.0)
    ap.add_argument("--warmup-s", type=float, default=4.0)
    ap.add_argument("--fleet-rates", default="10,15,20,30")
    ap.add_argument("--backends", default="fastdds,cyclonedds,mixed")
    ap.add_argument("--quick", action="store_true", help="fastdds only, 8 s windows, rates 10,20")
    args = ap.parse_args()
    if args.quick:
        args.duration_s, args.backends, args.fleet_rates = 8.0, "fastdds", "10,20"
    aisle = os.path.join(root, "deploy", "scenarios", "greenhouse-aisle.json")
    fleet = os.path.join(root, "deploy", "scenarios", "greenhouse-fleet.json")
    work = pl.temp_dir("daisy-bench-pipeline-")
    out = {"machine": {"cpus": os.cpu_count(), "load_avg_at_start": os.getloadavg(), "host": platform.node()},
           "goals": {"latency_p50_ms": 10, "latency_p99_ms": 30, "fleet_drop_rate": 0.01}}
    t_start = time.monotonic()

    stages = os.path.join(args.build, "tests", "pipeline_stages_bench")
    if os.access(stages, os.X_OK):
        run = subprocess.run([stages, "--scenario", aisle, "--duration-s", "20"], capture_output=True, text=True)
        out["baseline"] = json.loads(run.stdout) if run.returncode == 0 else {"error": run.stderr[-500:]}
    else:
        out["baseline"] = {"error": "pipeline_stages_bench not built"}
    print("baseline (in-process stages):", json.dumps(out["baseline"]), flush=True)

    domain = 200
    out["latency"] = {}
    for dds in args.backends.split(","):
        row = run_pipeline(args.build, aisle, dds, domain, args.duration_s, args.warmup_s, work)
        domain += 1
        out["latency"][dds] = row
        print("aisle 30 Hz %s: %s" % (dds, json.dumps(row)), flush=True)

    out["fleet"] = {}
    sustained = None
    for rate in [float(r) for r in args.fleet_rates.split(",")]:
        path = scenario_at_rate(fleet, rate, work)
        row = run_pipeline(args.build, path, "fastdds", domain, args.duration_s, args.warmup_s, work)
        domain += 1
        out["fleet"]["%g" % rate] = row
        # The goal's measure: frames the feature services drop. Frames lost before them (sim late, camera
        # behind) are in frame_loss and upstream_counters.
        ok = row.get("feature_drop_rate") is not None and row["feature_drop_rate"] <= 0.01
        print("fleet %g Hz: %s" % (rate, json.dumps(row)), flush=True)
        if ok:
            sustained = rate
        else:
            break
    out["sustained_fleet_rate_hz"] = sustained

    out["mothership"] = {}
    mothership = os.path.join(root, "deploy", "scenarios", "mothership.json")
    stages = os.path.join(args.build, "tests", "mothership_stages_bench")
    if os.access(stages, os.X_OK):
        run = subprocess.run([stages, "--scenario", mothership, "--duration-s", "20"], capture_output=True, text=True)
        out["mothership_baseline"] = json.loads(run.stdout) if run.returncode == 0 else {"error": run.stderr[-500:]}
    else:
        out["mothership_baseline"] = {"error": "mothership_stages_bench not built"}
    print("mothership baseline (in-process stages):", json.dumps(out["mothership_baseline"]), flush=True)
    in_process = out["mothership_baseline"].get("total_ms", {}).get("p50")
    for dds in [b for b in args.backends.split(",") if b != "mixed"]:
        row = run_mothership(args.build, dds, domain, args.duration_s + args.warmup_s, work)
        domain += 1
        p50 = row.get("command_latency_ms", {}).get("p50") if isinstance(row.get("command_latency_ms"), dict) else None
        row["in_process_p50_ms"] = in_process
        row["ratio_to_in_process"] = p50 / in_process if p50 and in_process else None
        out["mothership"][dds] = row
        print("mothership %s: %s" % (dds, json.dumps(row)), flush=True)
    loss_ok = [float(r) for r, row in out["fleet"].items() if row.get("frame_loss") is not None and row["frame_loss"] <= 0.01]
    out["sustained_fleet_rate_hz_no_frame_loss"] = max(loss_ok) if loss_ok else None
    base = out["baseline"].get("total_ms", {}).get("p50") if isinstance(out["baseline"], dict) else None
    lat = out["latency"].get("fastdds", {}).get("latency_ms", {}).get("p50")
    out["dds_overhead"] = {"end_to_end_p50_ms": lat, "in_process_p50_ms": base,
                           "ratio": lat / base if lat and base else None}
    out["machine"]["load_avg_at_end"] = os.getloadavg()
    out["wall_time_s"] = time.monotonic() - t_start
    with open(args.out, "w") as f:
        json.dump(out, f, indent=1)
    print("pipeline bench -> %s (%.0f s)" % (args.out, out["wall_time_s"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
