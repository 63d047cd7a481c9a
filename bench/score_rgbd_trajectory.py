"""Scores a tracked trajectory against the truth for bench/compare_rgbd_trajectory.sh. Both are
camera -> world poses as 4x4 text blocks named by the depth file ("scan NAME"); TRAJ holds the
tracked frames only, its first camera at identity. The truth is expressed in the first camera's
frame (T0^-1 Ti) and compared without any further alignment (the tracker anchors frame 0).
Prints "ATE_MM RPE_MM RPE_DEG TRACKED": the RMS camera position error over the tracked frames
(absolute trajectory error), the RMS translation and rotation error of the motion between
consecutive frames both tracked (relative pose error per frame), and the tracked count.
Usage: score_rgbd_trajectory.py GT_POSES TRAJ"""
import math
import sys

import numpy as np


def read_poses(path):
    """{name: 4x4} in file order (Python dicts keep it)."""
    poses, name, rows = {}, "", []
    for line in open(path):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("scan "):
            name = line[5:]
            continue
        rows.append([float(v) for v in line.split()])
        if len(rows) == 4:
            poses[name] = np.array(rows)
            rows = []
    return poses


def rotation_deg(m):
    return math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(m[:3, :3]) - 1) / 2))))


def main():
    truth, tracked = read_poses(sys.argv[1]), read_poses(sys.argv[2])
    names = list(truth)
    to_first = np.linalg.inv(truth[names[0]])
    truth = {n: to_first @ p for n, p in truth.items()}
    ate = [np.sum((tracked[n][:3, 3] - truth[n][:3, 3]) ** 2) for n in names if n in tracked]
    rpe_t, rpe_r = [], []
    for a, b in zip(names, names[1:]):
        if a in tracked and b in tracked:
            true_step = np.linalg.inv(truth[a]) @ truth[b]
            step = np.linalg.inv(tracked[a]) @ tracked[b]
            error = np.linalg.inv(true_step) @ step
            rpe_t.append(np.sum(error[:3, 3] ** 2))
            rpe_r.append(rotation_deg(error) ** 2)
    rms = lambda v: math.sqrt(sum(v) / len(v)) if v else float("nan")
    print(f"{1e3 * rms(ate):.2f} {1e3 * rms(rpe_t):.2f} {rms(rpe_r):.3f} {len(ate)}")


if __name__ == "__main__":
    main()
