#!/usr/bin/env python3
"""The fusion service's map file on a full disk: a greenhouse-aisle pipeline whose fusion writes its map to a
small tmpfs the test mounts, filled up while the robot chains targets, then freed.

  full_disk.py --build BUILD --scenario FILE --domain N [--dds fastdds]

While the disk is full the fusion keeps localizing (poses flow), says the map is not being saved (heartbeat
state degraded with the reason, map.save_failed counting, one log line) and publishes no record it could not
store. Once space returns it saves (map.saves counts again, state running), and the file holds every record
it published. Needs root (mount); exits 77 (skipped) without it. The tmpfs is unmounted at the end.
"""
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pipeline as pl  # noqa: E402

DEGRADED = 2  # msg::ServiceState::kDegraded


def main():
    ap = pl.test_arguments()
    ap.add_argument("--full-s", type=float, default=5.0, help="how long the disk stays full")
    args = ap.parse_args()
    if os.geteuid() != 0:
        print("skipped: mounting a tmpfs needs root")
        return 77

    work = pl.temp_dir()
    disk = os.path.join(work, "disk")
    os.makedirs(disk)
    subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", disk], check=True)
    failures = []
    pipe = probe = None
    try:
        probe = pl.Probe(args.build, args.dds, args.domain, work, topics="pose,heartbeat,map").start()
        pipe = pl.Pipeline(args.build, args.scenario, args.dds, args.domain, work, map_dir=disk)
        vehicle = pipe.scenario["vehicles"][0]["id"]
        source = pl.fnv1a64("fusion/" + vehicle)
        map_file = os.path.join(disk, vehicle + ".json")
        fusion = pipe.proc("fusion:" + vehicle)
        pipe.start()

        first = probe.wait_for(lambda e: e["e"] == "map" and e["source_id"] == source and e["status"] == 3, 40)
        pl.check(first is not None, "a target is calibrated and published before the disk fills", failures)
        # Fill the disk: what is left holds no snapshot.
        filler = os.path.join(disk, "filler")
        with open(filler, "wb") as f:
            try:
                while True:
                    f.write(b"\0" * 65536)
                    f.flush()
            except OSError:
                pass
        full_ns = pl.now_ns()
        mark = probe.count()
        degraded = probe.wait_for(lambda e: e["e"] == "heartbeat" and e["pid"] == fusion.pid and
                                  e["state"] == DEGRADED, 10, mark)
        pl.check(degraded is not None and "map not saved" in degraded["detail"],
                 "the heartbeat says the map is not being saved: %r" % (degraded["detail"] if degraded else None),
                 failures)
        time.sleep(args.full_s)
        poses = [e for e in probe.snapshot("pose") if e["recv_ns"] > full_ns + 1e9]
        pl.check(len(poses) > 10 * args.full_s, "poses keep flowing while the disk is full (%d in %.0f s)" %
                 (len(poses), args.full_s - 1), failures)
        records_full = [e for e in probe.snapshot("map") if e["source_id"] == source and e["recv_ns"] > full_ns + 5e8]
        pl.check(not records_full, "no record goes out while it cannot be stored (%d did)" % len(records_full),
                 failures)
        hb = probe.latest_heartbeat(fusion.pid)
        failed = hb["counters"].get("map.save_failed", 0) if hb else 0
        pl.check(failed > 0, "map.save_failed counts the refused saves (%d)" % failed, failures)
        errors = open(os.path.join(work, fusion.name + ".err")).read()
        pl.check(errors.count("map not saved") >= 1, "the log says the map is not saved (%d lines)" %
                 errors.count("map not saved"), failures)
        # Space returns.
        os.remove(filler)
        freed_ns = pl.now_ns()
        mark = probe.count()
        running = probe.wait_for(lambda e: e["e"] == "heartbeat" and e["pid"] == fusion.pid and e["state"] == 1, 10,
                                 mark)  # running again: set by the first save that succeeds
        pl.check(running is not None, "once space returns the map is saved and the state is running again", failures)
        record = probe.wait_for(lambda e: e["e"] == "map" and e["source_id"] == source, 10, mark)
        pl.check(record is not None, "records go out again (%.2f s after the space returned)" %
                 (((record["recv_ns"] - freed_ns) / 1e9) if record else float("nan")), failures)
        time.sleep(1.0)
        fusion_pid = fusion.pid
        os.kill(fusion_pid, 19)  # SIGSTOP: nothing more is written or published while the file is read
        time.sleep(0.3)
        published = pl.published_revisions(probe, source)
        lost = pl.records_missing(published, map_file)
        pl.check(not lost, "the map file holds every record published (%d targets; missing or older: %d)" %
                 (len(published), len(lost)), failures)
        os.kill(fusion_pid, 18)  # SIGCONT
        pl.check(not pipe.dead(), "every process still runs: %s" % pipe.dead(), failures)
    finally:
        if pipe:
            pipe.stop()
        if probe:
            probe.stop()
        subprocess.run(["umount", disk], check=False)
    return pl.verdict(failures, pipe.procs.values() if pipe else [])


if __name__ == "__main__":
    sys.exit(main())
