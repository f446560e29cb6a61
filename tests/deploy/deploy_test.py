#!/usr/bin/env python3
"""The deployment for real (tests/deploy/README.md): the image from the executables just built
(docker/Dockerfile, target runtime-prebuilt), the compose files under podman-compose on a compose
network of the test's own, `daisy watch` in a container on that network checking the poses against the
simulator's truth with the demo's bounds, an outside DDS program (plain C, Cyclone, idlc types) receiving
the poses, kill -9 of the fusion service and its restart, `down` and `up` with the map kept, a fleet of
three robot projects beside one simulator project, and the mothership. Everything it made (containers,
network, volumes, images, temporary files) is removed at the end, pass or fail.

  deploy_test.py --source DIR --bin-dir DIR --outside-reader FILE [--from-source] [--keep-base-image]
                 [--phases LIST]
"""
import argparse
import datetime
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

DOMAIN = 41
# The demo's bounds (tests/integration/pipeline/aisle_accuracy.py).
POSITION_RMSE_M = 0.02
YAW_RMSE_DEG = 0.5
TARGET_ERROR_M = 0.03
RECOVERY_S = 2.0
CONVERGE_WITHIN_S = 30.0  # tests/integration/mothership/closed_loop.py
CONTAINERS_CONF = """[containers]
default_ulimits = []
[engine]
cgroup_manager = "cgroupfs"
runtime = "runc"
"""
BASE_IMAGE = "docker.io/library/debian:bookworm"

failures = []
SKIPPED = 77  # ctest's SKIP_RETURN_CODE for this test


def log(text):
    print(text, flush=True)


def check(ok, text):
    log(("PASS " if ok else "FAIL ") + text)
    if not ok:
        failures.append(text)
    return ok


class Deployment:
    def __init__(self, args):
        self.args = args
        self.tmp = tempfile.mkdtemp(prefix="daisy-deploy-")
        os.chmod(self.tmp, 0o755)
        self.out = os.path.join(self.tmp, "out")
        os.makedirs(self.out)
        os.chmod(self.out, 0o777)  # the image's user (uid 10001) writes reports here
        conf = os.path.join(self.tmp, "containers.conf")
        with open(conf, "w") as f:
            f.write(CONTAINERS_CONF)
        self.env = dict(os.environ, CONTAINERS_CONF=conf)
        tag = f"t{os.getpid()}"
        self.image = f"localhost/daisy-test:{tag}"
        self.lan = f"daisy-test-{tag}"
        self.compose_dir = os.path.join(args.source, "deploy", "compose")
        self.projects = []  # (name, files, env)
        self.made_base_image = False
        self.image_built = False
        self.stages = []  # untagged images of the build stage (--from-source)

    # --- commands
    def run(self, cmd, env=None, check_rc=True, timeout=600, quiet=False):
        result = subprocess.run(cmd, env=env or self.env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True, timeout=timeout)
        if check_rc and result.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)}: exit {result.returncode}\n{result.stdout[-3000:]}")
        if not quiet and result.returncode != 0:
            log(result.stdout[-2000:])
        return result

    def podman(self, *args, **kw):
        return self.run(["podman", *args], **kw)

    # --- image
    def make_base_image(self):
        start = time.monotonic()
        made = self.run([os.path.join(self.args.source, "tests", "deploy", "make_base_image.sh")], timeout=900)
        lines = made.stdout.strip().splitlines()  # debootstrap's progress comes first, on stderr
        if lines and lines[-1] == "made":
            self.made_base_image = not self.args.keep_base_image
            log(f"base image {BASE_IMAGE} made with debootstrap in {time.monotonic() - start:.0f} s")

    def build_image(self):
        start = time.monotonic()
        if self.args.from_source:
            # The whole multi-stage build (target runtime) with the source as the context. The build stage
            # stays behind as an untagged image: removed with the rest.
            before = set(self.podman("images", "-a", "-q", "--no-trunc").stdout.split())
            self.podman("build", "--pull=never", "-f", os.path.join(self.args.source, "docker", "Dockerfile"), "-t",
                        self.image, self.args.source, timeout=7200)
            after = self.podman("images", "-q", "--no-trunc", "--filter", "dangling=true").stdout.split()
            self.stages = [i for i in after if i not in before]
            target = "runtime, from source"
        else:
            context = os.path.join(self.tmp, "context")
            os.makedirs(os.path.join(context, "deploy"))
            shutil.copytree(os.path.join(self.args.source, "docker"), os.path.join(context, "docker"))
            for part in ("scenarios", "compose"):
                shutil.copytree(os.path.join(self.args.source, "deploy", part), os.path.join(context, "deploy", part))
            self.run([os.path.join(self.args.source, "docker", "collect-runtime.sh"), self.args.bin_dir,
                      os.path.join(context, "dist")])
            self.podman("build", "--pull=never", "-f", os.path.join(context, "docker", "Dockerfile"), "--target",
                        "runtime-prebuilt", "-t", self.image, context, timeout=900)
            shutil.rmtree(context)
            target = "runtime-prebuilt"
        self.image_built = True
        size = int(self.podman("image", "inspect", "--format", "{{.Size}}", self.image).stdout.strip())
        log(f"image {self.image} (target {target}) built in {time.monotonic() - start:.0f} s, {size / 1e6:.0f} MB")
        # Every executable starts in the image (its libraries are all there).
        for exe in ("daisy", "daisy-sim", "daisy-camera", "daisy-feature", "daisy-homography", "daisy-fusion",
                    "daisy-servo"):
            rc = self.podman("run", "--rm", self.image, exe, "--help", check_rc=False, quiet=True).returncode
            check(rc == 0, f"{exe} --help runs in the image")
        user = self.podman("run", "--rm", self.image, "id", "-u").stdout.strip()
        check(user != "0", f"the image runs as a non-root user (uid {user})")

    # --- compose
    def compose_env(self, **extra):
        env = dict(self.env, DAISY_IMAGE=self.image, DAISY_LAN=self.lan, DAISY_DOMAIN=str(DOMAIN))
        env.update(extra)
        return env

    def up(self, project, files, **extra):
        env = self.compose_env(**extra)
        if (project, files) not in [(p, f) for p, f, _ in self.projects]:
            self.projects.append((project, files, env))
        cmd = ["podman-compose", "-p", project]
        for f in files:
            cmd += ["-f", os.path.join(self.compose_dir, f)]
        self.run(cmd + ["up", "-d"], env=env, timeout=300)

    def down(self, project):
        for p, files, env in self.projects:
            if p == project:
                cmd = ["podman-compose", "-p", p]
                for f in files:
                    cmd += ["-f", os.path.join(self.compose_dir, f)]
                self.run(cmd + ["down"], env=env, check_rc=False, quiet=True, timeout=300)

    def container(self, project, service):
        return f"{project}_{service}_1"

    def wait_healthy(self, name, timeout_s=90):
        """`podman healthcheck run` (the compose file's own check: `daisy health ...`) until it passes."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.podman("healthcheck", "run", name, check_rc=False, quiet=True, timeout=60).returncode == 0:
                return True
            time.sleep(2)
        return False

    def on_lan(self, *cmd, detach=False, name=None, mounts=()):
        """A container of the image on the test's compose network, with the services' network file."""
        args = ["run", "--network", self.lan, "-e", f"DAISY_DOMAIN={DOMAIN}", "-e",
                "DAISY_CONFIG=/etc/daisy/network/compose.toml", "-v", f"{self.out}:/out"]
        for host, inside in mounts:
            args += ["-v", f"{host}:{inside}:ro"]
        args += ["-d"] if detach else ["--rm"]
        if name:
            args += ["--name", name]
        return self.podman(*args, self.image, *cmd, check_rc=False, timeout=600)

    def watch(self, report, seconds, scenario, detach=False, name=None):
        return self.on_lan("daisy", "watch", "--scenario", f"/usr/share/daisy/scenarios/{scenario}", "--duration",
                           str(seconds), "--report", f"/out/{report}", detach=detach, name=name)

    def report(self, name):
        with open(os.path.join(self.out, name)) as f:
            return json.load(f)

    def started_at(self, name):
        text = self.podman("inspect", "--format", "{{.State.StartedAt}}", name).stdout.strip()
        # "2026-12-20 22:55:31.123456789 +0000 UTC": to epoch seconds (ns digits cut to µs).
        date, clock, zone = text.split()[:3]
        if "." in clock:
            head, frac = clock.split(".")
            clock = f"{head}.{frac[:6]}"
        stamp = datetime.datetime.strptime(f"{date} {clock} {zone}", "%Y-%m-%d %H:%M:%S.%f %z" if "." in clock
                                           else "%Y-%m-%d %H:%M:%S %z")
        return stamp.timestamp()

    def cleanup(self):
        for project, _, _ in reversed(self.projects):
            self.down(project)
        for extra in ("deploy-watch", "deploy-outside"):
            self.podman("rm", "-f", f"{extra}-{self.lan}", check_rc=False, quiet=True)
        volumes = self.podman("volume", "ls", "--format", "{{.Name}}", check_rc=False, quiet=True).stdout.split()
        for volume in volumes:
            if volume.startswith(self.lan + "-"):
                self.podman("volume", "rm", "-f", volume, check_rc=False, quiet=True)
        self.podman("network", "rm", "-f", self.lan, check_rc=False, quiet=True)
        if self.image_built:
            self.podman("rmi", "-f", self.image, *self.stages, check_rc=False, quiet=True)
        if self.made_base_image:
            self.podman("rmi", "-f", BASE_IMAGE, check_rc=False, quiet=True)
        shutil.rmtree(self.tmp, ignore_errors=True)


def vehicle_figures(report, vehicle):
    for v in report["summary"].get("vehicles", []):
        if v["vehicle"] == vehicle:
            return v
    return None


def check_accuracy(report, vehicle, what, min_poses):
    v = vehicle_figures(report, vehicle)
    if not check(v is not None, f"{what}: {vehicle} is in the report"):
        return
    primary = v["estimators"].get(v.get("primary", "rig"), {})
    poses = primary.get("poses", 0)
    rmse = primary.get("position_rmse_m")
    yaw = primary.get("yaw_rmse_deg")
    check(poses >= min_poses, f"{what}: {vehicle} {poses} poses (at least {min_poses})")
    check(rmse is not None and rmse <= POSITION_RMSE_M,
          f"{what}: {vehicle} position RMSE {rmse if rmse is None else f'{rmse * 100:.2f} cm'} "
          f"(at most {POSITION_RMSE_M * 100:.0f} cm)")
    check(yaw is not None and yaw <= YAW_RMSE_DEG, f"{what}: {vehicle} yaw RMSE {yaw} deg (at most {YAW_RMSE_DEG})")
    targets = v.get("targets", {})
    worst = targets.get("position_max_m")
    check(worst is None or worst <= TARGET_ERROR_M,
          f"{what}: {vehicle} chained targets worst {worst if worst is None else f'{worst * 100:.2f} cm'} "
          f"(at most {TARGET_ERROR_M * 100:.0f} cm)")


def greenhouse(d):
    project = f"{d.lan}-gh"
    start = time.monotonic()
    d.up(project, ["robot.yml", "greenhouse.yml"])
    log(f"greenhouse: 7 containers up in {time.monotonic() - start:.0f} s")
    fusion = d.container(project, "fusion")
    check(d.wait_healthy(fusion), "greenhouse: fusion's health check (daisy health) passes")
    check(d.wait_healthy(d.container(project, "sim")), "greenhouse: the simulator's health check passes")

    # The outside participant reads poses while daisy watch records the run.
    reader = d.args.outside_reader
    outside = f"deploy-outside-{d.lan}"
    d.on_lan("/probe/outside_pose_reader", str(DOMAIN), "50", "60", detach=True, name=outside,
             mounts=[(reader, "/probe/outside_pose_reader")])
    d.watch("greenhouse.json", 30, "greenhouse-aisle.json")
    d.podman("wait", outside, check_rc=False, timeout=120)
    text = d.podman("logs", outside, check_rc=False).stdout
    d.podman("rm", "-f", outside, check_rc=False, quiet=True)
    check("RESULT poses 50" in text, f"greenhouse: an outside Cyclone DDS program received poses ({text.strip()[-120:]})")
    check_accuracy(d.report("greenhouse.json"), "wmr1", "greenhouse", 300)

    # kill -9 of fusion's process: the restart policy brings it back, poses follow within RECOVERY_S.
    watcher = f"deploy-watch-{d.lan}"
    d.watch("restart.json", 25, "greenhouse-aisle.json", detach=True, name=watcher)
    time.sleep(8)
    pid = d.podman("inspect", "--format", "{{.State.Pid}}", fusion).stdout.strip()
    killed_at = time.time()
    os.kill(int(pid), 9)
    restarted = None
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        state = d.podman("inspect", "--format", "{{.State.Pid}}", fusion, check_rc=False, quiet=True).stdout.strip()
        if state not in ("", "0", pid):
            restarted = d.started_at(fusion)
            break
        time.sleep(0.2)
    d.podman("wait", watcher, check_rc=False, timeout=120)
    d.podman("rm", "-f", watcher, check_rc=False, quiet=True)
    if check(restarted is not None, "greenhouse: fusion came back after kill -9 (restart: unless-stopped)"):
        poses = sorted(p["t"] + p["latency_ms"] / 1000 for p in d.report("restart.json")["poses"]
                       if p["vehicle"] == "wmr1")
        after = [t for t in poses if t > restarted]
        first = after[0] - restarted if after else None
        log(f"greenhouse: killed at {killed_at:.3f}, restarted {restarted - killed_at:.2f} s later")
        check(first is not None and first <= RECOVERY_S,
              f"greenhouse: first pose {first if first is None else f'{first:.2f} s'} after the restart "
              f"(at most {RECOVERY_S} s)")

    # down and up: the map survives on its volume.
    logs = d.podman("logs", fusion, check_rc=False).stdout
    d.down(project)
    d.up(project, ["robot.yml", "greenhouse.yml"])
    check(d.wait_healthy(fusion), "greenhouse: fusion healthy again after down and up")
    logs = d.podman("logs", fusion, check_rc=False).stdout
    loaded = [line for line in logs.splitlines() if "targets loaded" in line]
    count = int(loaded[0].split(":")[-1].split()[0]) if loaded else 0
    check(count >= 10, f"greenhouse: after down and up the map file came back ({loaded[0].split('info: ')[-1] if loaded else 'no map loaded'})")
    d.down(project)


def fleet(d):
    sim_project = f"{d.lan}-sim"
    scenario = "/usr/share/daisy/scenarios/greenhouse-fleet.json"
    # wmr3's services on Cyclone DDS, the others and the simulator on Fast DDS: one fleet, two vendors.
    for vehicle in ("wmr1", "wmr2", "wmr3"):
        d.up(f"{d.lan}-{vehicle}", ["robot.yml"], VEHICLE=vehicle, DAISY_SCENARIO=scenario,
             DAISY_DDS="cyclonedds" if vehicle == "wmr3" else "fastdds")
    d.up(sim_project, ["greenhouse.yml"], DAISY_SCENARIO=scenario)
    check(d.wait_healthy(d.container(sim_project, "sim")), "fleet: the simulator's health check passes")
    d.watch("fleet.json", 45, "greenhouse-fleet.json")
    report = d.report("fleet.json")
    for vehicle in ("wmr1", "wmr2", "wmr3"):
        check_accuracy(report, vehicle, "fleet", 100)
    for vehicle in ("wmr1", "wmr2", "wmr3"):
        d.down(f"{d.lan}-{vehicle}")
    d.down(sim_project)


def mothership(d):
    project = f"{d.lan}-ms"
    d.up(project, ["mothership.yml"])
    check(d.wait_healthy(d.container(project, "servo")), "mothership: the servo's health check passes")
    # One whole run of the 40 s scenario: the simulator starts it again while daisy watch records.
    watcher = f"deploy-watch-{d.lan}"
    d.watch("mothership.json", 40, "mothership.json", detach=True, name=watcher)
    time.sleep(2)
    sim = d.container(project, "sim")
    d.podman("restart", sim)
    sim_start = d.started_at(sim)
    d.podman("wait", watcher, check_rc=False, timeout=120)
    d.podman("rm", "-f", watcher, check_rc=False, quiet=True)
    summary = d.report("mothership.json").get("uav_summary", {})
    drones = summary.get("drones", [])
    for x in drones:
        converged = x.get("converged_t")
        after = converged - sim_start if converged is not None else None
        check(after is not None and after <= CONVERGE_WITHIN_S,
              f"mothership: {x['uav']} ({x.get('tracked', 0)} errors tracked) ||e_v||, ||e_w|| < 1e-2 from "
              f"{after if after is None else f'{after:.1f} s'} after the run's start (at most {CONVERGE_WITHIN_S:.0f} s)")
    check(len(drones) == 3, f"mothership: {len(drones)} drones in the report (3 in the scenario)")
    check(summary.get("commands", 0) > 0, f"mothership: {summary.get('commands', 0)} velocity commands from the servo")
    d.down(project)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--source", required=True)
    ap.add_argument("--bin-dir", required=True)
    ap.add_argument("--from-source", action="store_true",
                    help="build the image's default target from the source (the whole multi-stage build)")
    ap.add_argument("--outside-reader", required=True)
    ap.add_argument("--keep-base-image", action="store_true", help="leave the debootstrap image made for the test")
    ap.add_argument("--phases", default="greenhouse,fleet,mothership")
    args = ap.parse_args()
    args.source, args.bin_dir, args.outside_reader = (os.path.abspath(p) for p in
                                                      (args.source, args.bin_dir, args.outside_reader))
    if os.geteuid() != 0:
        log("deploy_test: needs root (podman networks)")
        return 1
    if os.environ.get("DAISY_DEPLOY_TEST") == "skip":
        # Set by make_test_in_container.sh: there podman would have to run nested.
        log("deploy_test: skipped (DAISY_DEPLOY_TEST=skip)")
        return SKIPPED
    for tool in ("podman", "podman-compose", "debootstrap", "runc"):
        if shutil.which(tool) is None:
            log(f"deploy_test: {tool} is missing (scripts/debian-packages.txt installs it)")
            return 1
    d = Deployment(args)
    start = time.monotonic()
    try:
        d.make_base_image()
        d.build_image()
        phases = {"greenhouse": greenhouse, "fleet": fleet, "mothership": mothership}
        for name in args.phases.split(","):
            phase_start = time.monotonic()
            phases[name](d)
            log(f"{name}: {time.monotonic() - phase_start:.0f} s")
    except Exception as e:  # a failed step fails the test; cleanup still runs
        check(False, f"deploy_test: {e}")
    finally:
        d.cleanup()
    log(f"deploy_test: {len(failures)} failures in {time.monotonic() - start:.0f} s")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
