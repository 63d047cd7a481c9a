"""Scores bench/compare_odometry.sh: reads the lines of odometry_timer and open3d_odometry.py
("PAIR METHOD SECONDS STATUS M00 ... M23") on stdin, prints per pair and method the time, the
status, the rotation (degrees) and translation (mm) error against the synthetic pair's truth, and
against Open3D's hybrid result on the real pairs, then Open3D time / ours."""
import sys

import numpy as np


def pose(values):
    m = np.identity(4)
    m[:3, :] = np.array(values, dtype=float).reshape(3, 4)
    return m


def errors(a, b):
    d = np.linalg.inv(a) @ b
    angle = np.degrees(np.arccos(np.clip((np.trace(d[:3, :3]) - 1) / 2, -1, 1)))
    return angle, 1e3 * np.linalg.norm(a[:3, 3] - b[:3, 3])


def main():
    rows = {}
    for line in sys.stdin:
        f = line.split()
        if len(f) == 16:
            rows[(f[0], f[1])] = (float(f[2]), f[3], pose(f[4:]))
    print(f"{'pair':<10} {'side':<14} {'ms':>8} {'status':>8} {'ref':>10} {'rot_deg':>9} {'trans_mm':>9}")
    for (pair, side), (seconds, status, m) in rows.items():
        if side == "truth":
            continue
        ref_name = "truth" if pair == "synthetic" else "o3d_hybrid"
        ref = rows.get((pair, "truth" if pair == "synthetic" else "open3d_hybrid"))
        rot, trans = errors(ref[2], m) if ref else (float("nan"), float("nan"))
        print(f"{pair:<10} {side:<14} {1e3 * seconds:8.1f} {status:>8} {ref_name:>10} {rot:9.4f} {trans:9.3f}")
    for pair in sorted({p for p, _ in rows}):
        for ours, peer in (("ours_p2p", "open3d_hybrid"), ("ours_hybrid", "open3d_hybrid"),
                           ("ours_hybrid_1t", "open3d_hybrid_1t")):
            if (pair, ours) in rows and (pair, peer) in rows:
                ratio = rows[(pair, peer)][0] / rows[(pair, ours)][0]
                print(f"{pair}: {peer} time / {ours} time = {ratio:.2f}x")


if __name__ == "__main__":
    main()
