#!/usr/bin/env python3
"""kill -9 the fusion service of a running greenhouse-aisle pipeline again and again while it chains
targets and writes its map file, restarting it each time, and check that nothing it published is lost:

  map_crash.py --build BUILD --scenario FILE --domain N [--dds fastdds] [--kills 200] [--rate 0.5]

After each kill (the process is gone, every record it published has reached the probe):
  - the snapshot a restart loads (the map file, else `<file>.previous`, as mapping::loadMapForStart
    takes it) loads (`daisy map digest FILE` exits 0: format and checksum), and holds, for every target
    the fusion had published on daisy/map/targets, at least the revision it published: a record goes out
    only once it is durable;
  - the restarted fusion never finds a file it cannot load (no "map file not loaded", no `.damaged-`
    file), and removes the temporary files a kill mid-write left.
Each restarted fusion runs until it has published a record again; then half the kills come at a random
moment of the next 0.3 s (the saves' period is 0.25 s), the other half as soon as a save's temporary file
appears (a kill mid-write). How many kills caught a write in progress is printed.
"""
import os
import random
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pipeline as pl  # noqa: E402


def snapshot_path(map_file):
    """The file a restart would load: the map file, else the previous snapshot (a kill between the two
    renames of a save leaves only that)."""
    for candidate in (map_file, map_file + ".previous"):
        if os.path.exists(candidate):
            return candidate
    return None


def loads(build, path):
    daisy = os.path.join(build, "bin", "daisy")
    result = subprocess.run([daisy, "map", "digest", path], capture_output=True, text=True, timeout=30)
    return result.returncode == 0, (result.stdout + result.stderr).strip()


def check_quietly(condition, message, failures):
    """pl.check that prints only a failure (one line per kill would drown the summary)."""
    if not condition:
        pl.check(condition, message, failures)


def main():
    ap = pl.test_arguments()
    ap.add_argument("--kills", type=int, default=200)
    ap.add_argument("--rate", type=float, default=0.5, help="simulated seconds per wall second")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--fusion-args", default="", help="more options of the fusion service (space-separated)")
    args = ap.parse_args()
    rng = random.Random(args.seed)

    work = pl.temp_dir()
    failures = []
    probe = pl.Probe(args.build, args.dds, args.domain, work, topics="map").start()
    pipe = pl.Pipeline(args.build, args.scenario, args.dds, args.domain, work, rate=args.rate,
                       extra={"fusion": args.fusion_args.split()})
    vehicle = pipe.scenario["vehicles"][0]["id"]
    source = pl.fnv1a64("fusion/" + vehicle)
    map_file = os.path.join(work, "maps", vehicle + ".json")
    maps_dir = os.path.dirname(map_file)
    fusion = pipe.proc("fusion:" + vehicle)
    pipe.start()
    kills = mid_write = 0
    checked_records = 0
    try:
        first = probe.wait_for(lambda e: e["e"] == "map" and e["source_id"] == source, 30)
        pl.check(first is not None, "the fusion publishes map records", failures)
        if first is None:
            return 1
        while kills < args.kills:
            if not pipe.proc("sim").alive():
                print("the scenario ended after %d kills" % kills)
                break
            started = fusion.started_ns
            again = probe.wait_for(lambda e: e["e"] == "map" and e["source_id"] == source and e["recv_ns"] > started, 20)
            check_quietly(again is not None, "kill %d: the restarted fusion publishes records again" % (kills + 1),
                          failures)
            if rng.random() < 0.5:
                time.sleep(rng.uniform(0.0, 0.3))
            else:
                deadline = time.monotonic() + 1.0
                while time.monotonic() < deadline and not any(".tmp." in n for n in os.listdir(maps_dir)):
                    pass
            fusion.kill9()
            kills += 1
            temporaries = [n for n in os.listdir(maps_dir) if ".tmp." in n]
            mid_write += bool(temporaries)
            time.sleep(0.1)  # records in flight reach the probe
            published = pl.published_revisions(probe, source)
            path = snapshot_path(map_file)
            if path is None:
                check_quietly(not published, "kill %d: no map file, and nothing was published" % kills, failures)
            else:
                ok, text = loads(args.build, path)
                check_quietly(ok, "kill %d: %s loads (%s)" % (kills, os.path.basename(path), text), failures)
                lost = pl.records_missing(published, path) if ok else [(t, r, None) for t, r in published.items()]
                checked_records += len(published)
                check_quietly(not lost, "kill %d: every published record is in %s (%d targets; missing or older: %s)" %
                         (kills, os.path.basename(path), len(published), lost[:3]), failures)
            if len(failures) > 5:
                break
            fusion.start()
        errors = open(os.path.join(work, fusion.name + ".err")).read()
        pl.check("map file not loaded" not in errors,
                 "no restart found a map file it could not load (%d restarts)" % (fusion.starts - 1), failures)
        damaged = [n for n in os.listdir(maps_dir) if ".damaged-" in n]
        pl.check(not damaged, "no snapshot was set aside as damaged: %s" % damaged, failures)
        removed = errors.count("left by a writer that died mid-write")
        time.sleep(1.0)
        left = [n for n in os.listdir(maps_dir) if ".tmp." in n]
        pl.check(len(left) <= 1, "temporary files left at the end: %s (%d removed by restarts)" % (left, removed),
                 failures)
        pl.check(not failures, "after each of %d kills the snapshot loaded and held every record published before "
                 "(%d target records checked in all)" % (kills, checked_records), failures)
        print("%d kills, %d of them during a write (a temporary file left), %d temporaries removed at restarts; "
              "%d records published by the fusion in all" %
              (kills, mid_write, removed, sum(1 for e in probe.snapshot("map") if e["source_id"] == source)))
        pl.check(kills >= min(args.kills, 20), "at least %d kills before the scenario ended" % min(args.kills, 20),
                 failures)
    finally:
        pipe.stop()
        probe.stop()
    return pl.verdict(failures, pipe.procs.values())


if __name__ == "__main__":
    sys.exit(main())
