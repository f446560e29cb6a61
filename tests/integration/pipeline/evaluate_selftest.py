#!/usr/bin/env python3
"""pipeline_evaluate's own test: the truth scores zero error; a report shifted by 1.5 cm and turned by
0.4 deg scores exactly that; target ids given as names or as daisy ids match; a shifted target shows its
shift; a pose of an unknown vehicle is counted as unmatched.

  evaluate_selftest.py --build BUILD --scenario FILE
"""
import argparse
import json
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pipeline as pl  # noqa: E402


def evaluate(build, scenario, report, work):
    path = os.path.join(work, "r.json")
    with open(path, "w") as f:
        json.dump(report, f)
    run = subprocess.run([os.path.join(build, "tests", "pipeline_evaluate"), "--scenario", scenario, "--report", path],
                         capture_output=True, text=True, check=True)
    return json.loads(run.stdout)


def qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return [w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--scenario", required=True)
    args = ap.parse_args()
    work = pl.temp_dir()
    failures = []
    truth = json.loads(subprocess.run([os.path.join(args.build, "tests", "pipeline_evaluate"), "--scenario",
                                       args.scenario, "--truth-report", "0.5"], capture_output=True, text=True,
                                      check=True).stdout)
    ev = evaluate(args.build, args.scenario, truth, work)
    for name, v in ev["vehicles"].items():
        pl.check(v["position_rmse_m"] < 1e-9 and v["yaw_rmse_deg"] < 1e-6, "%s: truth scores zero" % name, failures)
    pl.check(all(t["reported"] and t["position_error_m"] < 1e-9 for t in ev["targets"].values()),
             "every target of the truth matches (numeric ids) with zero error", failures)

    shifted = json.loads(json.dumps(truth))
    half = math.radians(0.4) / 2
    for p in shifted["poses"]:
        p["position"][0] += 0.015
        p["quaternion_wxyz"] = qmul([math.cos(half), 0, 0, math.sin(half)], p["quaternion_wxyz"])
    scenario = pl.load_scenario(args.scenario)
    for i, t in enumerate(shifted["targets"]):
        t["id"] = scenario["targets"][i]["id"]          # names instead of numeric ids
        t["position"][2] += 0.02 if i == 1 else 0.0
    shifted["poses"].append({"t": 1.0, "vehicle": "no-such-vehicle", "position": [0, 0, 0],
                             "quaternion_wxyz": [1, 0, 0, 0], "method": "rig"})
    ev = evaluate(args.build, args.scenario, shifted, work)
    for name, v in ev["vehicles"].items():
        pl.check(abs(v["position_rmse_m"] - 0.015) < 1e-9, "%s: 1.5 cm shift gives RMSE %.6f m" % (
            name, v["position_rmse_m"]), failures)
        pl.check(abs(v["yaw_rmse_deg"] - 0.4) < 1e-6, "%s: 0.4 deg turn gives yaw RMSE %.6f deg" % (
            name, v["yaw_rmse_deg"]), failures)
    t1 = ev["targets"][scenario["targets"][1]["id"]]
    pl.check(abs(t1["position_error_m"] - 0.02) < 1e-9, "target named by its scenario id, 2 cm off: %.6f m" % (
        t1["position_error_m"]), failures)
    pl.check(ev["unmatched_poses"] == 1, "a pose of an unknown vehicle is unmatched", failures)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
