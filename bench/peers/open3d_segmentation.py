"""Open3D 0.16 side of bench/compare_segmentation.sh; same arguments and output as
bench/sac_timer.cpp: open3d_segmentation.py FILE RUNS THRESHOLD MAX_ITERATIONS

PointCloud.segment_plane(THRESHOLD, ransac_n=3, num_iterations=MAX_ITERATIONS,
probability=0.99) on FILE's finite points (NaN removed at reading, before timing). Open3D runs
the hypotheses in parallel (OpenMP) and refits the best plane on its inliers by least squares.
Its iteration count is not exposed (printed as 0).
"""
import sys

import open3d as o3d

from timing import median_seconds


def main():
    path, runs = sys.argv[1], int(sys.argv[2])
    threshold, iterations = float(sys.argv[3]), int(sys.argv[4])
    cloud = o3d.io.read_point_cloud(path, remove_nan_points=True, remove_infinite_points=True)
    result = {}

    def run():
        result["plane"], result["inliers"] = cloud.segment_plane(
            distance_threshold=threshold, ransac_n=3, num_iterations=iterations,
            probability=0.99)

    seconds = median_seconds(runs, run)
    a, b, c, d = (float(x) for x in result["plane"])
    print(f"{seconds:.6f} {len(result['inliers'])} {a:.9f} {b:.9f} {c:.9f} {d:.9f} 0")


if __name__ == "__main__":
    main()
