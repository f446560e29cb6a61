#!/usr/bin/env python3
"""Greenhouse aisle accuracy with real processes: runs
`daisy demo greenhouse --scenario FILE --dds X --domain N --report R` and checks the report against the
scenario's truth (pipeline_evaluate, common/scenario/truth):
  - vehicle position RMSE <= 2 cm and yaw RMSE <= 0.5 deg over every pose of the run;
  - every unknown (not surveyed) target seen at least 5 times is chained (status chained or calibrated),
    within 3 cm of its truth. "Seen" counts the frames whose daisy/features named the target, recorded
    by pipeline_probe on the same domain during the run;
  - the report's summary states the numbers of both estimators (the seed method and the rig estimator).
With --expect-coasted the scenario has a stretch without targets in view: the primary estimator must
publish coasted poses there (status coasted), at least --min-coasted of them, none more than
--coasted-error-m from the truth.
With --dev-shm-mb M the demo runs in a mount namespace of its own with an M MiB tmpfs on /dev/shm (a
container's default is 64 MB): every Fast DDS process must then say once that it leaves shared memory
out, and none may die of it (SIGBUS).

With --generate KIND:SEED it plays the scenario `daisy scenario generate` draws (a layout nobody tuned
for); --max-position-m and --max-yaw-deg bound the worst measured pose of each estimator's stream.

  aisle_accuracy.py --build BUILD (--scenario FILE | --generate KIND:SEED) --dds fastdds|cyclonedds|mixed
                    --domain N [--dev-shm-mb M] [--expect-coasted] [--max-position-m M] [--max-yaw-deg D]
"""
import argparse
import collections
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pipeline as pl  # noqa: E402


def estimator_numbers(summary):
    """{vehicle: {method: (position_rmse_m, yaw_rmse_deg)}} from the report's summary
    (tools/daisy/report.cpp: summary.vehicles[].estimators.{rig,seed})."""
    out = {}
    for v in summary.get("vehicles", []):
        out[v.get("vehicle")] = {m: (e.get("position_rmse_m"), e.get("yaw_rmse_deg"))
                                 for m, e in v.get("estimators", {}).items()}
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--scenario", help="the scenario file to play")
    ap.add_argument("--generate", metavar="KIND:SEED",
                    help="play `daisy scenario generate --kind KIND --seed SEED` instead of --scenario")
    ap.add_argument("--max-position-m", type=float, default=None, help="no pose further off (m)")
    ap.add_argument("--max-yaw-deg", type=float, default=None, help="no pose's yaw further off (deg)")
    ap.add_argument("--dds", required=True)
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--position-rmse-m", type=float, default=0.02)
    ap.add_argument("--yaw-rmse-deg", type=float, default=0.5)
    ap.add_argument("--target-error-m", type=float, default=0.03)
    ap.add_argument("--min-sightings", type=int, default=5)
    ap.add_argument("--duration", type=float, default=None, help="passed to daisy demo --duration")
    ap.add_argument("--expect-coasted", action="store_true")
    ap.add_argument("--coasted-error-m", type=float, default=0.10)
    ap.add_argument("--min-coasted", type=int, default=1, help="with --expect-coasted: at least this many")
    ap.add_argument("--dev-shm-mb", type=int, default=None, help="run the demo with a /dev/shm of this size")
    args = ap.parse_args()
    if args.dev_shm_mb and os.geteuid() != 0:
        print("SKIP: --dev-shm-mb needs root (a mount namespace)")
        return 77

    work = pl.temp_dir()
    failures = []
    if args.generate:
        kind, seed = args.generate.split(":")
        args.scenario = os.path.join(work, "%s-%s.json" % (kind, seed))
        subprocess.run([os.path.join(args.build, "bin", "daisy"), "scenario", "generate", "--kind", kind, "--seed", seed,
                        "-o", args.scenario], check=True)
    elif not args.scenario:
        ap.error("--scenario or --generate")
    report_path = os.path.join(work, "report.json")
    probe = pl.Probe(args.build, "fastdds" if args.dds == "mixed" else args.dds, args.domain, work,
                     topics="features,map").start()
    cmd = [os.path.join(args.build, "bin", "daisy"), "demo", "greenhouse", "--scenario", args.scenario,
           "--dds", args.dds, "--domain", str(args.domain), "--report", report_path]
    if args.duration:
        cmd += ["--duration", str(args.duration)]
    run_dir = os.path.join(work, "run")
    cmd += ["--run-dir", run_dir]
    if args.dev_shm_mb:
        # unshare makes the namespace's mounts private: the tmpfs is seen by the demo's processes only
        # and goes away with them.
        cmd = ["unshare", "--mount", "--propagation", "private", "sh", "-c",
               'mount -t tmpfs -o size=%dm daisy-small-shm /dev/shm && exec "$@"' % args.dev_shm_mb, "sh"] + cmd
    scenario = pl.load_scenario(args.scenario)
    length_s = max(v["trajectory"][-1]["t"] for v in scenario["vehicles"])
    print("running:", " ".join(cmd), flush=True)
    t0 = time.monotonic()
    demo = pl.Proc("demo", cmd, work).start()
    try:
        demo.popen.wait(timeout=(args.duration or length_s) + 120)
    except subprocess.TimeoutExpired:
        demo.popen.send_signal(2)
        try:
            demo.popen.wait(timeout=10)
        except subprocess.TimeoutExpired:
            pass
        demo.kill9()
        failures.append("daisy demo did not end within the scenario's length + 120 s")
    demo.kill9()
    elapsed = time.monotonic() - t0
    probe.stop()
    with open(os.path.join(work, "demo.out"), errors="replace") as f:
        print("--- daisy demo summary (%.0f s):\n%s---" % (elapsed, f.read()[-3000:]))
    pl.check(demo.returncode() == 0, "daisy demo exits 0 (got %s)" % demo.returncode(), failures)
    if not os.path.exists(report_path):
        print(demo.stderr_tail(40))
        pl.check(False, "daisy demo wrote the report", failures)
        return 1
    with open(report_path) as f:
        report = json.load(f)
    if args.dev_shm_mb:
        said = []
        logs = os.path.join(run_dir, "logs")
        for name in sorted(os.listdir(logs)) if os.path.isdir(logs) else []:
            with open(os.path.join(logs, name), errors="replace") as f:
                if "without shared memory" in f.read():
                    said.append(name)
        with open(os.path.join(work, "demo.err"), errors="replace") as f:
            if "without shared memory" in f.read():
                said.append("daisy")
        print("left shared memory out:", ", ".join(said))
        pl.check(len(said) >= 5, "the services and daisy say they leave shared memory out (%d logs)" % len(said),
                 failures)
    pl.check(report.get("dds") == args.dds, "report states dds %s (%s)" % (args.dds, report.get("dds")), failures)
    ev_run = subprocess.run([os.path.join(args.build, "tests", "pipeline_evaluate"), "--scenario", args.scenario,
                             "--report", report_path], capture_output=True, text=True)
    if ev_run.returncode != 0:
        print(ev_run.stderr)
        pl.check(False, "pipeline_evaluate reads the report", failures)
        return 1
    ev = json.loads(ev_run.stdout)
    pl.check(ev["unmatched_poses"] == 0, "every pose names a scenario vehicle (%d do not)" % ev["unmatched_poses"],
             failures)
    for vehicle in scenario["vehicles"]:
        v = ev["vehicles"].get(vehicle["id"])
        pl.check(v is not None and v["poses"] >= 10, "%s: %s poses in the report" % (
            vehicle["id"], v["poses"] if v else 0), failures)
        if not v:
            continue
        pl.check(v["position_rmse_m"] <= args.position_rmse_m, "%s: position RMSE %.2f cm (max %.2f cm) <= %.1f cm" % (
            vehicle["id"], 100 * v["position_rmse_m"], 100 * v["position_max_m"], 100 * args.position_rmse_m), failures)
        pl.check(v["yaw_rmse_deg"] <= args.yaw_rmse_deg, "%s: yaw RMSE %.3f deg (max %.3f) <= %.2f deg" % (
            vehicle["id"], v["yaw_rmse_deg"], v["yaw_max_deg"], args.yaw_rmse_deg), failures)


    sightings = collections.Counter()
    for e in probe.snapshot("features"):
        for tid in set(e["targets"]):
            sightings[tid] += 1
    chained_ok = 0
    for name, t in sorted(ev["targets"].items()):
        if t["surveyed"]:
            continue
        seen = sightings.get(t["daisy_id"], 0)
        status = t.get("status", "-")
        err = t.get("position_error_m")
        line = "%-6s seen %4d, %s, status %s, error %s" % (
            name, seen, "reported" if t["reported"] else "not reported", status,
            "%.2f cm" % (100 * err) if err is not None else "-")
        if seen < args.min_sightings:
            print("     " + line + " (seen < %d: not required)" % args.min_sightings)
            continue
        good = t["reported"] and status in ("chained", "calibrated") and err <= args.target_error_m
        chained_ok += good
        pl.check(good, line, failures)
    print("%d unknown targets chained within %.0f cm" % (chained_ok, 100 * args.target_error_m))
    pl.check(not ev["unmatched_targets"], "every reported target is a scenario target (%s)" % ev["unmatched_targets"],
             failures)
    stated = estimator_numbers(report.get("summary", {}))
    for vehicle in scenario["vehicles"]:
        methods = stated.get(vehicle["id"], {})
        both = all(m in methods and None not in methods[m] for m in ("seed", "rig"))
        pl.check(both, "%s: summary states both estimators' position and yaw RMSE: %s" % (
            vehicle["id"], ", ".join("%s %.2f cm %.3f deg" % (m, 100 * p, y) if p is not None and y is not None
                                     else "%s -" % m for m, (p, y) in sorted(methods.items())) or "none"), failures)
    # The worst measured pose of each estimator's stream (primary or not), from the report's summary.
    for v in report.get("summary", {}).get("vehicles", []):
        for method, e in sorted(v.get("estimators", {}).items()):
            worst_m, worst_deg = e.get("position_max_m"), e.get("yaw_max_deg")
            if args.max_position_m is not None and worst_m is not None:
                pl.check(worst_m <= args.max_position_m, "%s %s: no measured pose more than %.0f cm off (worst %.2f cm)" % (
                    v.get("vehicle"), method, 100 * args.max_position_m, 100 * worst_m), failures)
            if args.max_yaw_deg is not None and worst_deg is not None:
                pl.check(worst_deg <= args.max_yaw_deg, "%s %s: no measured pose's yaw more than %.1f deg off (worst %.3f)" % (
                    v.get("vehicle"), method, args.max_yaw_deg, worst_deg), failures)
    if args.expect_coasted:
        for v in report.get("summary", {}).get("vehicles", []):
            primary = v.get("estimators", {}).get(v.get("primary"), {})
            n, worst = primary.get("coasted", 0), primary.get("coasted_position_max_m")
            pl.check(n >= args.min_coasted and worst is not None and worst <= args.coasted_error_m,
                     "%s: %d coasted poses (>= %d), worst %s from the truth (<= %.0f cm)" % (
                         v.get("vehicle"), n, args.min_coasted, "%.2f cm" % (100 * worst) if worst is not None else "-",
                         100 * args.coasted_error_m), failures)
    if failures:
        print(demo.stderr_tail(40))
        print("%d check(s) failed" % len(failures))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
