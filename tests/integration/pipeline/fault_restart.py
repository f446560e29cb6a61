#!/usr/bin/env python3
"""kill -9 one service of a running greenhouse-aisle pipeline mid-run, restart it with the same command
line, and measure how long until the pipeline produces poses again (within 2 s).

  fault_restart.py --build BUILD --scenario FILE --service sim|camera|feature|homography|fusion
                   --domain N [--dds fastdds|cyclonedds|mixed]

What "poses again" means per service (a pose that could not exist without the restarted process):
  camera / feature of camera C: the first pose on daisy/vehicle/pose received after the restart whose
      sources name camera C (and the first features of C);
  homography: the first homography received after the restart, and the first pose after it;
  sim, fusion: the first pose received after the restart.
The time is measured from the restart (the new process's spawn) to that pose's arrival at the probe.
The longest interval between poses around the fault is printed too.
"""
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pipeline as pl  # noqa: E402


def main():
    ap = pl.test_arguments()
    ap.add_argument("--service", required=True, choices=pl.Pipeline.SERVICES)
    ap.add_argument("--limit-s", type=float, default=2.0, help="fail beyond this (the goal)")
    ap.add_argument("--run-before-s", type=float, default=4.0)
    ap.add_argument("--down-s", type=float, default=1.0)
    args = ap.parse_args()

    work = pl.temp_dir()
    failures = []
    probe = pl.Probe(args.build, "fastdds" if args.dds == "mixed" else args.dds, args.domain, work).start()
    pipe = pl.Pipeline(args.build, args.scenario, args.dds, args.domain, work)
    vehicle = pipe.scenario["vehicles"][0]
    camera = vehicle["cameras"][0]["id"]
    camera_id = pl.fnv1a64(camera)
    key = {"sim": "sim", "camera": "camera:" + camera, "feature": "feature:" + camera,
           "homography": "homography:" + vehicle["id"], "fusion": "fusion:" + vehicle["id"]}[args.service]
    pipe.start()
    victim = pipe.proc(key)
    try:
        first = probe.wait_for(lambda e: e["e"] == "pose", 30)
        pl.check(first is not None, "poses flow before the fault (first pose %.2f s after start)" %
                 ((first["recv_ns"] - victim.started_ns) / 1e9 if first else float("nan")), failures)
        if first is None:
            print("dead processes:", pipe.dead())
            for p in pipe.procs.values():
                print("--", p.name, "\n" + p.stderr_tail())
            return 1
        # Poses from the camera under test before the fault (the scenario must let it see targets).
        if args.service in ("camera", "feature"):
            seen = probe.wait_for(lambda e: e["e"] == "pose" and any(s[1] == camera_id for s in e["sources"]), 20)
            pl.check(seen is not None, "poses use camera %s before the fault" % camera, failures)
        time.sleep(args.run_before_s)
        old_pid = victim.pid
        kill_ns = pl.now_ns()
        victim.kill9()
        time.sleep(args.down_s)
        others_dead = [d for d in pipe.dead() if d[0] != victim.name]
        pl.check(not others_dead, "no other process died while %s was down: %s" % (victim.name, others_dead),
                 failures)
        mark = probe.count()
        victim.start()
        restart_ns = victim.started_ns

        def after(e):
            return e["recv_ns"] > restart_ns

        if args.service in ("camera", "feature"):
            pose = probe.wait_for(lambda e: e["e"] == "pose" and after(e) and any(s[1] == camera_id
                                                                                  for s in e["sources"]), 15, mark)
            feat = probe.wait_for(lambda e: e["e"] == "features" and after(e) and e["camera_id"] == camera_id, 15,
                                  mark)
            if feat:
                print("first features of %s %.3f s after the restart" % (camera, (feat["recv_ns"] - restart_ns) / 1e9))
        elif args.service == "homography":
            hom = probe.wait_for(lambda e: e["e"] == "homography" and after(e), 15, mark)
            pl.check(hom is not None, "homographies resume after the restart", failures)
            t_hom = hom["recv_ns"] if hom else restart_ns
            if hom:
                print("first homography %.3f s after the restart" % ((t_hom - restart_ns) / 1e9))
            pose = probe.wait_for(lambda e: e["e"] == "pose" and e["recv_ns"] > t_hom, 15, mark)
        else:
            pose = probe.wait_for(lambda e: e["e"] == "pose" and after(e), 15, mark)
        resume_s = (pose["recv_ns"] - restart_ns) / 1e9 if pose else float("inf")
        pl.check(pose is not None and resume_s <= args.limit_s,
                 "%s: poses resume %.3f s after the restart (limit %.1f s)" % (args.service, resume_s, args.limit_s),
                 failures)
        hb = probe.wait_for(lambda e: e["e"] == "heartbeat" and e["pid"] == victim.pid, 10, mark)
        pl.check(hb is not None and victim.pid != old_pid,
                 "the restarted %s (pid %d) publishes heartbeats" % (victim.name, victim.pid), failures)
        poses = [e["recv_ns"] for e in probe.snapshot("pose") if e["recv_ns"] > first["recv_ns"]]
        gaps = [(b - a) / 1e9 for a, b in zip(poses, poses[1:]) if b > kill_ns - 1e9]
        if gaps:
            print("longest interval between poses from the kill on: %.3f s (down %.1f s)" % (max(gaps), args.down_s))
        # Poses keep coming a while after the restart.
        time.sleep(2.0)
        later = [e for e in probe.snapshot("pose") if e["recv_ns"] > pl.now_ns() - 1_000_000_000]
        pl.check(len(later) > 0, "poses still flow 2 s after the restart (%d in the last second)" % len(later),
                 failures)
        pl.check(not pipe.dead(), "every process still runs: %s" % pipe.dead(), failures)
    finally:
        result = pipe.stop()
        probe.stop()
    slow = {n: r for n, r in result.items() if r[2] or (r[0] not in (0, None))}
    if slow:
        print("note: processes that did not end cleanly on SIGTERM within 3 s:", slow)
    return pl.verdict(failures, pipe.procs.values())


if __name__ == "__main__":
    sys.exit(main())
