"""Open3D 0.16 side of bench/compare_clustering.sh: cluster_dbscan on FILE's finite points.

open3d_clusters.py FILE RUNS EPS MIN_POINTS OUT
prints "MEDIAN_SECONDS CLUSTERS" over RUNS runs and writes one label per line to OUT (-1 = noise).
Open3D precomputes every neighbourhood in parallel (OpenMP), then grows clusters serially.
"""
import sys

import numpy as np
import open3d as o3d

from timing import median_seconds


def main():
    path, runs, eps, min_points, out = sys.argv[1:6]
    cloud = o3d.io.read_point_cloud(path, remove_nan_points=True, remove_infinite_points=True)
    result = {}

    def run():
        result["labels"] = np.asarray(cloud.cluster_dbscan(float(eps), int(min_points)))

    seconds = median_seconds(int(runs), run)
    labels = result["labels"]
    np.savetxt(out, labels, fmt="%d")
    print(f"{seconds:.6f} {int(labels.max()) + 1 if labels.size else 0}")


if __name__ == "__main__":
    main()
