#!/usr/bin/env python3
"""Bad input to a running greenhouse-aisle pipeline: a feature service fed malformed
images and a fusion service fed homographies and features of unknown targets and unknown cameras, NaNs
and stale stamps drop them, count them by reason in daisy/heartbeat, keep running and keep producing poses.

  bad_input.py --build BUILD --scenario FILE --domain N [--dds fastdds|cyclonedds] [--count 20]

For each kind, pipeline_fault_publisher sends --count samples; the check is that in the receiving
service's heartbeat (matched by pid) some dropped.* counter rose by at least half of them more than
its natural rate (measured in a quiet window before the faults: superseded frames and the like) explains. Features kinds count if the fusion or the homography service (both may
read daisy/features) dropped them.
"""
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pipeline as pl  # noqa: E402

IMAGE_KINDS = ["image_wrong_step", "image_wrong_size", "image_unknown_encoding", "image_truncated"]
FUSION_KINDS = ["homography_unknown_target", "homography_unknown_camera", "homography_nan", "homography_stale",
                "features_unknown_target", "features_unknown_camera", "features_nan", "features_stale"]


def dropped(heartbeat):
    return {k: v for k, v in heartbeat["counters"].items() if k.startswith("dropped")} if heartbeat else {}


def rises(before, after):
    return {k: v - before.get(k, 0) for k, v in after.items() if v > before.get(k, 0)}


def main():
    ap = pl.test_arguments()
    ap.add_argument("--count", type=int, default=20)
    ap.add_argument("--kinds", default=",".join(IMAGE_KINDS + FUSION_KINDS))
    args = ap.parse_args()

    work = pl.temp_dir()
    failures = []
    probe = pl.Probe(args.build, args.dds, args.domain, work).start()
    pipe = pl.Pipeline(args.build, args.scenario, args.dds, args.domain, work)
    vehicle = pipe.scenario["vehicles"][0]
    camera = vehicle["cameras"][0]
    intr = camera["intrinsics"]
    services = {"feature": pipe.proc("feature:" + camera["id"]), "fusion": pipe.proc("fusion:" + vehicle["id"]),
                "homography": pipe.proc("homography:" + vehicle["id"])}
    pipe.start()
    table = []
    try:
        first = probe.wait_for(lambda e: e["e"] == "pose", 30)
        pl.check(first is not None, "poses flow before the faults", failures)
        if first is None:
            for p in pipe.procs.values():
                print("--", p.name, p.alive(), "\n" + p.stderr_tail())
            return 1
        pids = {name: p.pid for name, p in services.items()}

        def heartbeat_after(service, t_ns, timeout_s=5.0):
            pid = pids[service]
            return probe.wait_for(lambda e: e["e"] == "heartbeat" and e["pid"] == pid and e["recv_ns"] > t_ns,
                                  timeout_s)

        # Quiet window: what the services drop on their own (e.g. superseded frames), per second.
        quiet_s = 4.0
        t0 = pl.now_ns()
        q0 = {s: heartbeat_after(s, t0) for s in services}
        time.sleep(quiet_s)
        t1 = pl.now_ns()
        q1 = {s: heartbeat_after(s, t1) for s in services}
        natural_rate = {}
        for s in services:
            span = max((q1[s]["recv_ns"] - q0[s]["recv_ns"]) / 1e9, 0.5) if q0[s] and q1[s] else 1.0
            natural_rate[s] = {k: n / span for k, n in rises(dropped(q0[s]), dropped(q1[s])).items()}
        print("natural drops per second:", natural_rate)

        for kind in args.kinds.split(","):
            receivers = ["feature"] if kind.startswith("image") else \
                ["fusion"] if kind.startswith("homography") else ["fusion", "homography"]
            ts = pl.now_ns()
            before = {s: heartbeat_after(s, ts) for s in receivers}
            readers = 1 if kind.startswith("image") else 2
            cmd = [os.path.join(args.build, "tests", "pipeline_fault_publisher"), "--dds", args.dds, "--domain",
                   str(args.domain), "--kind", kind, "--count", str(args.count), "--camera", camera["id"],
                   "--vehicle", vehicle["id"], "--width", str(intr["width"]), "--height", str(intr["height"]),
                   "--readers", str(readers)]
            run = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
            sent = json.loads(run.stdout.strip().splitlines()[-1]) if run.stdout.strip() else {}
            if run.returncode != 0:
                print("fault publisher:", run.returncode, run.stdout, run.stderr)
            t2 = pl.now_ns()
            after = {s: heartbeat_after(s, t2 + 500_000_000) for s in receivers}
            counted = {}
            for s in receivers:
                if not before[s] or not after[s]:
                    continue
                span = (after[s]["recv_ns"] - before[s]["recv_ns"]) / 1e9
                for name, n in rises(dropped(before[s]), dropped(after[s])).items():
                    excess = n - natural_rate[s].get(name, 0.0) * span
                    if excess >= args.count / 2:
                        counted[s + ":" + name] = n
            table.append((kind, sent.get("sent", 0), counted))
            pl.check(bool(counted), "%-26s sent %s, counted as %s" % (kind, sent.get("sent"), counted or "nothing"),
                     failures)
        for name, p in services.items():
            pl.check(p.alive() and p.pid == pids[name], "%s still runs (pid %d)" % (name, pids[name]), failures)
        t_end = pl.now_ns()
        pose = probe.wait_for(lambda e: e["e"] == "pose" and e["recv_ns"] > t_end, 3)
        pl.check(pose is not None, "poses keep coming after the faults", failures)
        pl.check(not pipe.dead(), "no process died: %s" % pipe.dead(), failures)
    finally:
        pipe.stop()
        probe.stop()
    print("kind, sent, counters that rose:")
    for kind, sent, counted in table:
        print("  %-26s %3s %s" % (kind, sent, json.dumps(counted)))
    return pl.verdict(failures, pipe.procs.values())


if __name__ == "__main__":
    sys.exit(main())
