#!/usr/bin/env python3
"""Three robots on three hosts share the fleet's target map: each robot's services run in a network namespace
of its own, the simulator and the observing probe in a fourth, all joined by a bridge in a fifth (the test
makes them and deletes them). On deploy/scenarios/greenhouse-fleet.json:

  fleet_hosts.py --build BUILD --scenario FILE --domain N [--robot3-dds fastdds|cyclonedds]

- robot 1 (wmr1) calibrates aisle A, robot 2 (wmr2) aisle B; robot 3 (wmr3) starts later, in aisle A, and its
  first poses are within 3 cm of the truth, resting on targets its own map has not calibrated;
- robot 3, joining late, holds the whole fused map (as many records as robot 1 holds) within 2 s;
- kill -9 of robot 1's fusion and a restart: its own map comes back from its file, the others' records from
  its peers, within 2 s;
- robot 2's link is cut for 10 s while both sides keep working (robot 2 keeps publishing poses, counted by its
  heartbeat; robots 1 and 3 by the probe), then restored; with the cameras paused so that the records stop
  changing, the three fusion services' fused-map digests (heartbeat map.digest) are equal within 5 s.
Fast DDS shared memory is off everywhere, so that every sample crosses the bridge. The simulator stands in
for the robots' own sensors: one in the fourth namespace and one in robot 2's, on the same epoch (a camera
renders a tick once, the second copy of its truth is stale), so robot 2's cameras still see while its link is
cut. The fusion services send a heartbeat every 0.25 s, the resolution of the times measured. Needs root
(ip netns); exits 77 (skipped) without it.
"""
import argparse
import math
import os
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pipeline as pl  # noqa: E402

CALIBRATED = 3  # msg::TargetStatus::kCalibrated


def run(*command):
    return subprocess.run(list(command), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode == 0


class Hosts:
    """One namespace per host on a bridge: <tag>-<host>, veth0 in each, 10.203.<domain>.<i>/24, a multicast
    route for discovery. Deleted by close() (and with them the veths and the bridge)."""

    def __init__(self, domain, names):
        self.tag = "dfh%d" % os.getpid()
        self.bridge = self.tag + "-br"
        self.names = list(names)
        self.made = []
        self.ok = self._make(self.bridge) and run("ip", "-n", self.bridge, "link", "add", "br0", "type", "bridge") and \
            run("ip", "-n", self.bridge, "link", "set", "br0", "up")
        for i, name in enumerate(self.names):
            ns, port = self.ns(name), "v%d" % i
            self.ok = self.ok and self._make(ns) and \
                run("ip", "link", "add", "veth0", "netns", ns, "type", "veth", "peer", "name", port, "netns",
                    self.bridge) and \
                run("ip", "-n", self.bridge, "link", "set", port, "master", "br0") and \
                run("ip", "-n", self.bridge, "link", "set", port, "up") and \
                run("ip", "-n", ns, "link", "set", "lo", "up") and \
                run("ip", "-n", ns, "addr", "add", self.address(name, domain) + "/24", "dev", "veth0") and \
                run("ip", "-n", ns, "link", "set", "veth0", "up") and \
                run("ip", "-n", ns, "route", "add", "224.0.0.0/4", "dev", "veth0")
        self.domain = domain

    def _make(self, ns):
        if not run("ip", "netns", "add", ns):
            return False
        self.made.append(ns)
        return True

    def ns(self, name):
        return "%s-%s" % (self.tag, name)

    def address(self, name, domain=None):
        return "10.203.%d.%d" % (self.domain if domain is None else domain, self.names.index(name) + 1)

    def wrap(self, name, argv):
        return ["ip", "netns", "exec", self.ns(name)] + argv

    def link(self, name, up):
        return run("ip", "-n", self.bridge, "link", "set", "v%d" % self.names.index(name), "up" if up else "down")

    def close(self):
        for ns in reversed(self.made):
            run("ip", "netns", "del", ns)


def pose_error(pose, truths):
    """Distance from the pose to the truth of the same vehicle nearest in stamp (None beyond 5 ms)."""
    best = min(truths, key=lambda t: abs(t["stamp_ns"] - pose["stamp_ns"]), default=None)
    if best is None or abs(best["stamp_ns"] - pose["stamp_ns"]) > 5_000_000:
        return None
    return math.dist(pose["position"], best["position"])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--robot3-dds", default="fastdds", choices=("fastdds", "cyclonedds"))
    ap.add_argument("--robot3-start-s", type=float, default=24.0, help="simulated time robot 3's services start")
    args = ap.parse_args()
    if os.geteuid() != 0:
        print("skipped: network namespaces need root")
        return 77

    work = pl.temp_dir()
    failures = []
    robots = ["wmr1", "wmr2", "wmr3"]
    hosts = Hosts(args.domain, ["world"] + robots)
    pipe = probe = None
    try:
        if not hosts.ok:
            pl.check(False, "the namespaces and the bridge are made", failures)
            return 1
        pipe = pl.Pipeline(args.build, args.scenario, "fastdds", args.domain, work)
        vehicle_of = {}
        for vehicle in pipe.scenario["vehicles"]:
            for camera in vehicle["cameras"]:
                vehicle_of["camera:" + camera["id"]] = vehicle_of["feature:" + camera["id"]] = vehicle["id"]
            vehicle_of["homography:" + vehicle["id"]] = vehicle_of["fusion:" + vehicle["id"]] = vehicle["id"]
        for key, proc in pipe.procs.items():
            host = vehicle_of.get(key, "world")
            argv = list(proc.argv)
            i = argv.index("--loopback")
            argv[i:i + 1] = ["--no-shared-memory", "--interface", hosts.address(host)]
            if host == "wmr3" and args.robot3_dds != "fastdds":
                argv[argv.index("--dds") + 1] = args.robot3_dds
            if key.startswith("fusion:"):
                argv += ["--heartbeat-period", "0.25"]
            proc.argv = hosts.wrap(host, argv)
        probe = pl.Probe(args.build, "fastdds", args.domain, work, topics="pose,heartbeat,map,truth")
        probe.argv = hosts.wrap("world", probe.argv + ["--interface", hosts.address("world")])
        probe.start()

        def procs_of(robot):
            return [p for k, p in pipe.procs.items() if vehicle_of.get(k) == robot]

        def start(robot):
            for service in ("fusion", "homography", "feature", "camera"):
                for k, p in pipe.procs.items():
                    if vehicle_of.get(k) == robot and k.startswith(service + ":"):
                        p.start()

        def heartbeat(robot, since=0, timeout_s=5, condition=lambda e: True):
            pid = pipe.proc("fusion:" + robot).pid
            return probe.wait_for(lambda e: e["e"] == "heartbeat" and e["pid"] == pid and condition(e), timeout_s,
                                  since)

        def sim_time_s():
            truths = probe.snapshot("truth")
            return (truths[-1]["stamp_ns"] - sim_epoch_ns) / 1e9 if truths else 0.0

        start("wmr1")
        start("wmr2")
        sim = pipe.proc("sim")
        sim_epoch_ns = pl.now_ns() + 2_000_000_000
        sim.argv += ["--epoch-ns", str(sim_epoch_ns)]
        # Robot 2's own copy of the world (its sensors while its link is cut).
        inner = ["sim/wmr2" if a == "sim" else a for a in sim.argv[len(hosts.wrap("world", [])):]]
        inner[inner.index("--interface") + 1] = hosts.address("wmr2")
        sim2 = pipe.procs["sim2"] = pl.Proc("sim2", hosts.wrap("wmr2", inner), work)
        time.sleep(2.0)  # the robots' services discover each other before the clock starts
        sim.start()
        sim2.start()

        # Robot 3 starts later, in aisle A.
        while sim_time_s() < args.robot3_start_s and sim.alive():
            time.sleep(0.1)
        hb1 = probe.latest_heartbeat(pipe.proc("fusion:wmr1").pid)
        records_before = hb1["counters"].get("map.records", 0) if hb1 else 0
        start("wmr3")
        fusion3 = pipe.proc("fusion:wmr3")
        joined_ns = fusion3.started_ns
        mark = probe.count()
        full = heartbeat("wmr3", mark, 10, lambda e: e["counters"].get("map.records", 0) >= records_before)
        took = (full["recv_ns"] - joined_ns) / 1e9 if full else float("inf")
        pl.check(took <= 2.0, "robot 3 joining late holds the fused map (%d records, as robot 1) %.2f s after its "
                 "fusion started (<= 2 s)" % (records_before, took), failures)
        source3 = pl.fnv1a64("fusion/wmr3")
        first = []
        deadline = time.monotonic() + 15
        while len(first) < 10 and time.monotonic() < deadline:
            first = [e for e in probe.snapshot("pose") if e["source_id"] == source3 and not e["coasted"]][:10]
            time.sleep(0.2)
        truths3 = [t for t in probe.snapshot("truth") if t["name"] == "wmr3"]
        errors = [pose_error(p, truths3) for p in first]
        surveyed_ids = {(1 << 32) | t["code"] for t in pipe.scenario["targets"] if t.get("surveyed")}
        on_fleet = sum(1 for p in first if any(s[0] not in surveyed_ids for s in p["sources"]))
        pl.check(len(first) == 10 and all(e is not None and e <= 0.03 for e in errors),
                 "robot 3's first %d poses are within 3 cm of the truth (errors %s mm); %d of them rest on targets "
                 "another robot calibrated" % (len(first), " ".join("%.1f" % (1e3 * e) if e is not None else "?"
                                                                     for e in errors), on_fleet), failures)
        pl.check(on_fleet > 0, "robot 3 is localized on the fleet's targets, not only the surveyed one", failures)

        # kill -9 robot 1's fusion; its map comes back from its file and from its peers.
        while sim_time_s() < args.robot3_start_s + 6 and sim.alive():
            time.sleep(0.1)
        fusion1 = pipe.proc("fusion:wmr1")
        hb1 = probe.latest_heartbeat(fusion1.pid)
        records_before = hb1["counters"].get("map.records", 0) if hb1 else 0
        fusion1.kill9()
        time.sleep(1.0)
        mark = probe.count()
        fusion1.start()
        back = heartbeat("wmr1", mark, 10, lambda e: e["counters"].get("map.records", 0) >= records_before)
        took = (back["recv_ns"] - fusion1.started_ns) / 1e9 if back else float("inf")
        log1 = open(os.path.join(work, fusion1.name + ".err")).read()
        pl.check("targets loaded" in log1, "robot 1's restarted fusion loads its map file", failures)
        pl.check(took <= 2.0, "robot 1's fusion holds the fleet's %d records again %.2f s after its restart" %
                 (records_before, took), failures)

        # Cut robot 2's link for 10 s; both sides keep working.
        hb2 = probe.latest_heartbeat(pipe.proc("fusion:wmr2").pid)
        poses2_before = hb2["counters"].get("processed.poses", 0) if hb2 else 0
        cut_ns = pl.now_ns()
        pl.check(hosts.link("wmr2", False), "robot 2's link is cut", failures)
        time.sleep(10.0)
        others = {s: sum(1 for e in probe.snapshot("pose") if e["source_id"] == pl.fnv1a64("fusion/" + s) and
                         e["recv_ns"] > cut_ns + 1e9) for s in ("wmr1", "wmr3", "wmr2")}
        pl.check(hosts.link("wmr2", True), "robot 2's link is restored", failures)
        restored_ns = pl.now_ns()
        # The cameras pause, so the records stop changing; the digests must agree within 5 s.
        cameras = [p for k, p in pipe.procs.items() if k.startswith("camera:")]
        for p in cameras:
            os.kill(p.pid, signal.SIGSTOP)
        mark = probe.count()
        hb2 = heartbeat("wmr2", mark, 10)
        poses2 = (hb2["counters"].get("processed.poses", 0) if hb2 else 0) - poses2_before
        pl.check(others["wmr2"] == 0 and poses2 > 50,
                 "robot 2 kept localizing on its own during the cut (%d poses, none reached the other side)" % poses2,
                 failures)
        pl.check(others["wmr1"] > 50 and others["wmr3"] > 50, "robots 1 and 3 kept localizing (%d, %d poses)" %
                 (others["wmr1"], others["wmr3"]), failures)
        equal_at = None
        latest, digests = {}, {}
        while pl.now_ns() < restored_ns + 8e9:
            for robot in robots:
                pid = pipe.proc("fusion:" + robot).pid
                for e in reversed(probe.snapshot("heartbeat")):
                    if e["pid"] == pid:
                        latest[robot] = e
                        break
            digests = {r: e["counters"].get("map.digest") for r, e in latest.items()}
            if len(digests) == 3 and len(set(digests.values())) == 1 and \
                    all(e["recv_ns"] > restored_ns for e in latest.values()):
                equal_at = max(e["recv_ns"] for e in latest.values())
                break
            time.sleep(0.1)
        # When each robot first showed the digest the others came to (where it lagged).
        final = digests.get("wmr2")
        reached = {}
        for robot in robots:
            pid = pipe.proc("fusion:" + robot).pid
            hit = next((e for e in probe.snapshot("heartbeat") if e["pid"] == pid and e["recv_ns"] > restored_ns and
                        e["counters"].get("map.digest") == final), None)
            reached[robot] = (hit["recv_ns"] - restored_ns) / 1e9 if hit else float("inf")
        for p in cameras:
            os.kill(p.pid, signal.SIGCONT)
        took = (equal_at - restored_ns) / 1e9 if equal_at else float("inf")
        pl.check(took <= 5.0, "the three fused-map digests are equal %.2f s after the link returned (%s)" %
                 (took, ", ".join("%s %016x: %d records, %d in conflict" % (
                     r, digests[r] or 0, latest[r]["counters"].get("map.records", 0),
                     latest[r]["counters"].get("map.conflicts", 0)) for r in sorted(latest))), failures)
        print("robot 2's digest reached after the link returned: " +
              ", ".join("%s %.2f s" % (r, t) for r, t in sorted(reached.items())))

        # Who calibrated what.
        for robot, aisle in (("wmr1", "a"), ("wmr2", "b")):
            calibrated = {e["target_name"] for e in probe.snapshot("map")
                          if e["source_id"] == pl.fnv1a64("fusion/" + robot) and e["status"] == CALIBRATED}
            pl.check(sum(1 for n in calibrated if n.startswith(aisle)) >= 8,
                     "%s calibrated aisle %s: %s" % (robot, aisle.upper(), " ".join(sorted(calibrated))), failures)
        pl.check(not pipe.dead(), "every process still runs: %s" % [d[:2] for d in pipe.dead()], failures)
    finally:
        if pipe:
            pipe.stop()
        if probe and probe.popen:
            probe.stop()
        hosts.close()
    return pl.verdict(failures, pipe.procs.values() if pipe else [])


if __name__ == "__main__":
    sys.exit(main())
