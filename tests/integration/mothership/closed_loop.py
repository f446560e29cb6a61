#!/usr/bin/env python3
"""The mothership closed loop through `daisy demo mothership`: every service its own process,
the drones flown by the servo's commands while the mothership moves.

  closed_loop.py --daisy BIN/daisy --scenario FILE --dds fastdds|cyclonedds --domain N [--goal-file]

Checks, per drone: the errors the services compute are below 1e-2 (||e_v|| and ||e_w||) from some time
within 30 s of simulated time to the end; the true final position is within 2 cm and the attitude within
1 degree of the desired pose; the drone was never lost; and the errors agree with the true ones within the
covariance the fusion service publishes (the normalized error squared, printed). The mothership's true
path moves throughout. With --goal-file the goal is written first by daisy-homography --write-goal and given to
the demo as a file instead of being rendered by the fusion service.
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

CHI2_3_95 = 7.815  # 95% quantiles of chi-squared with 3 and 1 degrees of freedom
CHI2_1_95 = 3.841


def solve(A, b):
    """x with A x = b (Gauss-Jordan with partial pivoting); None when singular."""
    n = len(b)
    M = [list(A[i]) + [b[i]] for i in range(n)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(M[r][c]))
        if abs(M[p][c]) < 1e-300:
            return None
        M[c], M[p] = M[p], M[c]
        for r in range(n):
            if r != c:
                f = M[r][c] / M[c][c]
                M[r] = [x - f * y for x, y in zip(M[r], M[c])]
    return [M[i][n] / M[i][i] for i in range(n)]


def norm(v):
    return math.sqrt(sum(x * x for x in v))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--daisy", required=True)
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--dds", default="fastdds")
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--goal-file", action="store_true")
    ap.add_argument("--converge-within-s", type=float, default=30.0)
    ap.add_argument("--tilt-noise-deg", type=float, default=0.0,
                    help="drones tilt by this sigma (roll, pitch) every tick, against the paper's level assumption: "
                         "the errors are reported, the accuracy limits are not applied")
    args = ap.parse_args()
    work = tempfile.mkdtemp(prefix="daisy-mothership-")
    failures = []

    def check(ok, text):
        print(("ok   " if ok else "FAIL ") + text, flush=True)
        if not ok:
            failures.append(text)

    try:
        if args.tilt_noise_deg > 0:
            scenario = json.load(open(args.scenario))
            for v in scenario["vehicles"]:
                if v.get("commanded"):
                    v["tilt_noise_deg"] = args.tilt_noise_deg
            args.scenario = os.path.join(work, "tilted.json")
            json.dump(scenario, open(args.scenario, "w"))
            print("drones tilt by sigma %.2f deg (roll and pitch, every tick)" % args.tilt_noise_deg)
        strict = args.tilt_noise_deg == 0
        bin_dir = os.path.dirname(os.path.abspath(args.daisy))
        command = [args.daisy, "demo", "mothership", "--scenario", args.scenario, "--dds", args.dds, "--domain",
                   str(args.domain), "--report", os.path.join(work, "report.json")]
        if args.goal_file:
            goal = os.path.join(work, "goal.json")
            w = subprocess.run([os.path.join(bin_dir, "daisy-homography"), "--scenario", args.scenario, "--vehicle",
                                "mothership", "--write-goal", goal], capture_output=True, text=True, timeout=60)
            check(w.returncode == 0 and os.path.exists(goal), "daisy-homography --write-goal wrote the goal file")
            if w.returncode != 0:
                print(w.stderr)
                return 1
            command += ["--goal", goal]
        run = subprocess.run(command, capture_output=True, text=True, timeout=300)
        print(run.stdout)
        check(run.returncode == 0, "daisy demo mothership exits 0 (got %d)" % run.returncode)
        if run.returncode != 0:
            print(run.stderr[-3000:])
            return 1
        report = json.load(open(os.path.join(work, "report.json")))
        check(not report["summary"]["services_died"], "no service died")
        drones = report["uav_summary"]["drones"]
        check(len(drones) == 3, "three drones in the report")
        for d in drones:
            name = d["uav"]
            print("%s: start %.2f m / %.1f deg from its desired pose" %
                  (name, d.get("start_position_error_m", float("nan")), d.get("start_attitude_error_deg", float("nan"))))
            check(d.get("start_position_error_m", 0) >= 1.0 and d.get("start_attitude_error_deg", 0) >= 20.0,
                  "%s starts at least 1 m and 20 deg away" % name)
            converged = d.get("converged_t")
            check_or_report = check if strict else (lambda ok, text: print(("     " if ok else "NOTE ") + text))
            check_or_report(converged is not None and converged <= args.converge_within_s,
                  "%s: ||e_v||, ||e_w|| < 1e-2 from t = %s s on (limit %.0f s)" % (name, converged, args.converge_within_s))
            check_or_report(d.get("final_position_error_m", 1) <= 0.02,
                  "%s: true final position %.2f cm from the desired one (limit 2 cm)" % (name, 100 * d.get("final_position_error_m", 1)))
            check_or_report(d.get("final_attitude_error_deg", 90) <= 1.0,
                  "%s: true final attitude %.3f deg from the desired one (limit 1 deg)" % (name, d.get("final_attitude_error_deg", 90)))
            check(d.get("lost", 1) == 0 and d.get("ambiguous", 1) == 0,
                  "%s: never lost nor ambiguous (%s lost, %s ambiguous)" % (name, d.get("lost"), d.get("ambiguous")))
            # Errors against the truth, normalized by the published covariance: e_v (3 degrees of freedom) and
            # the yaw part of e_w (1; with level drones imposed, e_w's roll and pitch parts are zero by
            # construction and have no variance to normalize by).
            nees_v, nees_w = [], []
            for row in report["uav"]:
                if row["uav"] != name or row["status"] != "tracked" or "true_e_v" not in row:
                    continue
                dv = [a - b for a, b in zip(row["e_v"], row["true_e_v"])]
                C = [row["covariance"][6 * i:6 * i + 3] for i in range(3)]
                x = solve(C, dv)
                if x is not None:
                    nees_v.append(sum(a * b for a, b in zip(dv, x)))
                var_wz = row["covariance"][35]
                if var_wz > 0:
                    nees_w.append((row["e_w"][2] - row["true_e_w"][2]) ** 2 / var_wz)
            # The goal's corner errors are one draw for the whole run, so the images' samples are not
            # independent: the share inside the bound is checked loosely (seen: e_v 92-94%, yaw 79-92%).
            for label, values, bound, dof, share in (("e_v", nees_v, CHI2_3_95, 3, 0.85),
                                                     ("e_w yaw", nees_w, CHI2_1_95, 1, 0.70)):
                if not values:
                    check(False, "%s: true errors and covariances of %s in the report" % (name, label))
                    continue
                within = sum(1 for v in values if v <= bound) / len(values)
                print("%s: %s normalized error squared over %d images: mean %.2f (%d expected), %.0f%% within the "
                      "95%% bound" % (name, label, len(values), sum(values) / len(values), dof, 100 * within))
                check_or_report(within >= share, "%s: %s within the propagated uncertainty (%.0f%% of images inside "
                                "the 95%% bound; at least %.0f%%)" % (name, label, 100 * within, 100 * share))
        path = [p["true_position"] for p in report["poses"] if p["vehicle"] == "mothership" and "true_position" in p]
        span = max(norm([a - b for a, b in zip(p, path[0])]) for p in path) if path else 0
        late = [p for p in report["poses"] if p["vehicle"] == "mothership" and p["t"] > 25 and "true_position" in p]
        late_span = max(norm([a - b for a, b in zip(p["true_position"], late[0]["true_position"])]) for p in late) if late else 0
        check(span > 0.3 and late_span > 0.1,
              "the mothership moves throughout (%.2f m from its start, %.2f m after t = 25 s)" % (span, late_span))
        lat = report["uav_summary"]["command_latency_ms"]
        print("latency image stamp -> velocity command: p50 %s ms, p99 %s ms (%d commands)" %
              (lat["p50"], lat["p99"], lat["count"]))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    if failures:
        print("%d check(s) failed" % len(failures))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
