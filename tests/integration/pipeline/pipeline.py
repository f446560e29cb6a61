"""Launcher and observers for daisy pipeline integration tests and the pipeline benchmark.

Starts the services (build/bin/daisy-<name>) as separate processes on DDS loopback, one sim, one camera
and one feature process per camera, one homography and one fusion process per vehicle, as `daisy demo`
starts them; watches the pipeline through pipeline_probe (a passive DDS reader that
prints one JSON line per sample); kills, restarts and stops processes. Every process started here is in
its own process group and is killed at exit, on SIGTERM/SIGINT (ctest's timeout) and on failure.
"""
import argparse
import atexit
import json
import os
import signal
import subprocess
import sys
import tempfile
import shutil
import threading
import time

_live = []          # every Proc started and not yet reaped
_tempdirs = []


def _cleanup():
    for proc in list(_live):
        proc.kill9()
    for d in _tempdirs:
        if os.environ.get("DAISY_KEEP_TEMP"):
            print("kept", d, file=sys.stderr)
        else:
            shutil.rmtree(d, ignore_errors=True)


def _on_signal(signum, _frame):
    _cleanup()
    sys.exit(128 + signum)


atexit.register(_cleanup)
signal.signal(signal.SIGTERM, _on_signal)
signal.signal(signal.SIGINT, _on_signal)


def temp_dir(prefix="daisy-pipeline-"):
    d = tempfile.mkdtemp(prefix=prefix)
    _tempdirs.append(d)
    return d


def now_ns():
    return time.clock_gettime_ns(time.CLOCK_REALTIME)


def fnv1a64(name):
    """runtime::stableId: FNV-1a 64 of the name."""
    h = 0xcbf29ce484222325
    for b in name.encode():
        h ^= b
        h = (h * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h


class Proc:
    """One child process; stdout/stderr appended to <dir>/<name>.out/.err (restarts append)."""

    def __init__(self, name, argv, workdir, env=None):
        self.name, self.argv, self.workdir, self.env = name, list(argv), workdir, env
        self.popen = None
        self.started_ns = 0
        self.starts = 0

    def start(self):
        out = open(os.path.join(self.workdir, self.name + ".out"), "ab")
        err = open(os.path.join(self.workdir, self.name + ".err"), "ab")
        env = dict(os.environ)
        if self.env:
            env.update(self.env)
        self.started_ns = now_ns()
        self.popen = subprocess.Popen(self.argv, stdout=out, stderr=err, stdin=subprocess.DEVNULL,
                                      start_new_session=True, env=env)
        out.close()
        err.close()
        self.starts += 1
        _live.append(self)
        return self

    @property
    def pid(self):
        return self.popen.pid if self.popen else None

    def alive(self):
        return self.popen is not None and self.popen.poll() is None

    def returncode(self):
        return None if self.popen is None else self.popen.poll()

    def _reaped(self):
        if self in _live:
            _live.remove(self)

    def kill9(self):
        """kill -9 of the process (its group: nothing it started survives)."""
        if self.popen is None:
            return
        if self.popen.poll() is None:
            try:
                os.killpg(self.popen.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self.popen.wait()
        self._reaped()

    def stop(self, timeout_s=3.0):
        """SIGTERM, wait; SIGKILL after timeout_s. Returns (exit code, seconds to exit, killed)."""
        if self.popen is None:
            return None, 0.0, False
        if self.popen.poll() is not None:
            self._reaped()
            return self.popen.returncode, 0.0, False
        t0 = time.monotonic()
        try:
            os.kill(self.popen.pid, signal.SIGTERM)
        except ProcessLookupError:
            pass
        try:
            code = self.popen.wait(timeout=timeout_s)
            killed = False
        except subprocess.TimeoutExpired:
            self.kill9()
            code, killed = self.popen.returncode, True
        # The group too (a helper child left behind would keep DDS traffic going).
        try:
            os.killpg(self.popen.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        self._reaped()
        return code, time.monotonic() - t0, killed

    def stderr_tail(self, n=15):
        try:
            with open(os.path.join(self.workdir, self.name + ".err"), errors="replace") as f:
                return "".join(f.readlines()[-n:])
        except OSError:
            return ""


class Probe(Proc):
    """pipeline_probe: collects its JSON lines (events) in memory as they arrive."""

    def __init__(self, build, dds, domain, workdir, topics="pose,heartbeat,features,homography,map", name="probe"):
        super().__init__(name, [os.path.join(build, "tests", "pipeline_probe"), "--dds", dds, "--domain", str(domain),
                                "--topics", topics], workdir)
        self.events = []
        self.lock = threading.Lock()
        self.cond = threading.Condition(self.lock)
        self.thread = None

    def start(self):
        err = open(os.path.join(self.workdir, self.name + ".err"), "ab")
        self.started_ns = now_ns()
        self.popen = subprocess.Popen(self.argv, stdout=subprocess.PIPE, stderr=err, stdin=subprocess.DEVNULL,
                                      start_new_session=True)
        err.close()
        _live.append(self)
        self.thread = threading.Thread(target=self._read, daemon=True)
        self.thread.start()
        if not self.wait_for(lambda e: e["e"] == "ready", 20):
            raise RuntimeError("pipeline_probe did not start: " + self.stderr_tail())
        return self

    def _read(self):
        for line in self.popen.stdout:
            try:
                event = json.loads(line)
            except ValueError:
                continue
            with self.cond:
                self.events.append(event)
                self.cond.notify_all()

    def wait_for(self, predicate, timeout_s, since_index=0):
        """First event (from since_index) with predicate(event) true, or None after timeout_s."""
        deadline = time.monotonic() + timeout_s
        i = since_index
        with self.cond:
            while True:
                while i < len(self.events):
                    if predicate(self.events[i]):
                        return self.events[i]
                    i += 1
                left = deadline - time.monotonic()
                if left <= 0:
                    return None
                self.cond.wait(min(left, 0.2))

    def snapshot(self, kind=None):
        with self.lock:
            return [e for e in self.events if kind is None or e["e"] == kind]

    def count(self):
        with self.lock:
            return len(self.events)

    def stop(self, timeout_s=3.0):
        result = super().stop(timeout_s)
        if self.thread:
            self.thread.join(timeout=2)
        return result

    def latest_heartbeat(self, pid):
        with self.lock:
            for e in reversed(self.events):
                if e["e"] == "heartbeat" and e["pid"] == pid:
                    return e
        return None


def load_scenario(path):
    with open(path) as f:
        return json.load(f)


def bin_path(build, name):
    return os.path.join(build, "bin", "daisy-" + name)


class Pipeline:
    """Every service of a scenario as its own process. dds: 'fastdds', 'cyclonedds' or 'mixed' (camera
    and feature on Cyclone DDS, the rest on Fast DDS, as `daisy demo --dds mixed`)."""

    SERVICES = ("sim", "camera", "feature", "homography", "fusion")

    def __init__(self, build, scenario_path, dds, domain, workdir, rate=1.0, epoch_ns=None, extra=None,
                 vehicles=None, log_level="info", estimator="rig", map_dir=None):
        self.build, self.scenario_path, self.dds, self.domain = build, scenario_path, dds, domain
        self.workdir = workdir
        self.map_dir = map_dir or os.path.join(workdir, "maps")  # the fusion services' map files
        self.scenario = load_scenario(scenario_path)
        self.epoch_ns = epoch_ns
        self.estimator = estimator
        self.rate = rate
        self.extra = extra or {}
        self.log_level = log_level
        self.procs = {}
        for vehicle in self.scenario["vehicles"]:
            if vehicles and vehicle["id"] not in vehicles:
                continue
            for camera in vehicle["cameras"]:
                self.procs["camera:" + camera["id"]] = self._proc("camera", camera["id"], vehicle["id"])
                self.procs["feature:" + camera["id"]] = self._proc("feature", camera["id"], vehicle["id"])
            self.procs["homography:" + vehicle["id"]] = self._proc("homography", None, vehicle["id"])
            self.procs["fusion:" + vehicle["id"]] = self._proc("fusion", None, vehicle["id"])
        self.procs["sim"] = self._proc("sim", None, None)

    def backend_of(self, service):
        if self.dds == "mixed":
            return "cyclonedds" if service in ("camera", "feature") else "fastdds"
        return self.dds

    def _proc(self, service, camera, vehicle):
        # The command lines of tools/daisy/launch_plan.cpp (what `daisy demo` runs).
        instance = service + ("/" + camera if camera else "/" + vehicle if vehicle else "")
        argv = [bin_path(self.build, service), "--scenario", self.scenario_path, "--dds", self.backend_of(service),
                "--domain", str(self.domain), "--loopback", "--instance", instance, "--log-level", self.log_level]
        if service == "sim":
            # No --epoch-ns unless asked: a restarted sim then starts a new epoch (stamps keep rising).
            argv += ["--rate", str(self.rate), "--on-end", "exit"]
            if self.epoch_ns is not None:
                argv += ["--epoch-ns", str(self.epoch_ns)]
        elif service == "camera":
            argv += ["--camera", camera, "--source", "synthetic"]
        elif service == "feature":
            argv += ["--camera", camera]
        elif service == "homography":
            argv += ["--vehicle", vehicle]
        else:
            os.makedirs(self.map_dir, exist_ok=True)
            argv += ["--vehicle", vehicle, "--estimator", self.estimator, "--map-file",
                     os.path.join(self.map_dir, vehicle + ".json")]
        argv += self.extra.get(service, [])
        return Proc(instance.replace("/", "-"), argv, self.workdir)

    def start(self, order=("fusion", "homography", "feature", "camera", "sim")):
        """Starts consumers first so nothing published early is missed."""
        for service in order:
            for key, proc in self.procs.items():
                if key.split(":")[0] == service:
                    proc.start()
        return self

    def proc(self, key):
        return self.procs[key]

    def dead(self):
        """Processes that ended on their own (name, exit code, stderr tail)."""
        return [(p.name, p.returncode(), p.stderr_tail()) for p in self.procs.values()
                if p.popen is not None and not p.alive()]

    def stop(self):
        """SIGTERM to every process at once, then wait: {name: (code, seconds, killed)}."""
        for p in self.procs.values():
            if p.alive():
                try:
                    os.kill(p.pid, signal.SIGTERM)
                except ProcessLookupError:
                    pass
        return {p.name: p.stop(3.0) for p in self.procs.values()}


def percentile(values, q):
    if not values:
        return None
    v = sorted(values)
    k = (len(v) - 1) * q / 100.0
    lo, hi = int(k), min(int(k) + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (k - lo)


def check(condition, message, failures):
    print(("ok   " if condition else "FAIL ") + message, flush=True)
    if not condition:
        failures.append(message)


def test_arguments(description=None):
    """The options every pipeline test takes: --build, --scenario, --domain, --dds (default fastdds)."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--build", required=True)
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--dds", default="fastdds")
    return ap


def published_revisions(probe, source_id):
    """{target id: the highest revision the probe saw source_id publish on daisy/map/targets}."""
    out = {}
    for e in probe.snapshot("map"):
        if e["source_id"] == source_id:
            out[e["target_id"]] = max(out.get(e["target_id"], 0), e["revision"])
    return out


def records_missing(published, map_path):
    """(target, published revision, revision in the map file or None) of every published record the file
    at map_path does not hold at that revision or later."""
    held = {t["id"]: t["revision"] for t in json.load(open(map_path))["targets"]}
    return [(t, r, held.get(t)) for t, r in published.items() if held.get(t, -1) < r]


def verdict(failures, procs):
    """The exit code of a test: 0, or 1 after the stderr tail of every process and the count of failures."""
    if not failures:
        return 0
    for p in procs:
        print("-- stderr of %s:\n%s" % (p.name, p.stderr_tail()))
    print("%d check(s) failed" % len(failures))
    return 1
