#!/usr/bin/env python3
"""Prints each daisy benchmark beside its OpenCV baseline from geometry.json: medians and the speed ratio."""
import json
import sys

PAIRS = [  # (daisy, baseline, goal: baseline time / daisy time at least)
    ("BM_EstimateDecompose_Daisy", "BM_EstimateDecompose_OpenCV", 4.0),
    ("BM_PlanarPose_Daisy", "BM_PlanarPose_OpenCVIppe", 3.0),
]


def medians(rows):
    found = {}
    for row in rows:
        if row.get("aggregate_name") == "median":
            found[row["run_name"]] = row
        elif row.get("run_type") == "iteration":
            found.setdefault(row["run_name"], row)
    return found


def main(path):
    with open(path) as f:
        rows = medians(json.load(f)["benchmarks"])
    for daisy, baseline, goal in PAIRS:
        if daisy not in rows or baseline not in rows:
            print(f"{daisy}: not in {path}")
            continue
        d, b = rows[daisy], rows[baseline]
        ratio = b["cpu_time"] / d["cpu_time"]
        accuracy = ", ".join(f"{k} {d[k]:.4g} vs {b[k]:.4g}" for k in ("rot_err_deg", "t_err_mm", "t_rel_err") if k in d)
        print(f"{daisy}: {d['cpu_time']:.0f} ns, {baseline} {b['cpu_time']:.0f} ns: {ratio:.2f}x "
              f"(goal >= {goal:g}x: {'met' if ratio >= goal else 'NOT met'}); {accuracy}")


if __name__ == "__main__":
    main(sys.argv[1])
