#!/usr/bin/env python3
"""Prints daisy's detector beside OpenCV's ArUco and libapriltag from vision.json: the speed ratios
(baseline CPU time / daisy's) with each side's recall beside them, and the rendered frames' corner RMSE.
A ratio counts at equal recall only where the recalls printed are equal (OpenCV's ArUco does not reach
libapriltag's on the real photographs, see detector_bench.cpp)."""
import json
import sys

# (daisy, baseline, goal: baseline time / daisy time at least)
PAIRS = [
    ("BM_Detect_Daisy", "BM_Detect_OpenCVAruco", 2.0),
    ("BM_Detect_Daisy", "BM_Detect_OpenCVArucoTuned", 2.0),
    ("BM_Detect_Daisy", "BM_Detect_AprilTag3FullResolution", 1.0),
    ("BM_Detect_Daisy", "BM_Detect_AprilTag3", 1.0),
    ("BM_Sway_DaisyStream", "BM_Sway_AprilTag3FullResolution", 1.0),
    ("BM_Sway_DaisyStream", "BM_Sway_DaisyWholeImage", 1.0),
    ("BM_RealPhotos_Daisy", "BM_RealPhotos_OpenCVAruco", 2.0),
    ("BM_RealPhotos_Daisy", "BM_RealPhotos_AprilTag3", 1.0),
]


def recall(row):
    if "recall" in row:
        return f"recall {row['recall']:.3f} ({row['tags_found']:.0f}/{row['tags_expected']:.0f}), " \
               f"other ids {row['other_ids']:.0f}"
    return f"detection rate {row['detection_rate']:.3f}, corner RMSE {row['corner_rmse_px']:.3f} px, " \
           f"false {row['false_detections']:.0f}"


def main(path):
    with open(path) as f:
        rows = {r["run_name"].split("/")[0]: r for r in json.load(f)["benchmarks"]
                if r.get("run_type", "iteration") == "iteration"}
    failed = False
    for daisy, baseline, goal in PAIRS:
        if daisy not in rows or baseline not in rows:
            print(f"{daisy} / {baseline}: not in {path}")
            continue
        d, b = rows[daisy], rows[baseline]
        ratio = b["cpu_time"] / d["cpu_time"]
        met = ratio >= goal
        failed |= not met
        print(f"{baseline} / {daisy}: {b['cpu_time']:.2f} / {d['cpu_time']:.2f} ms = {ratio:.2f}x "
              f"(goal >= {goal:g}x: {'met' if met else 'NOT met'})\n"
              f"    daisy: {recall(d)}\n    baseline: {recall(b)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
