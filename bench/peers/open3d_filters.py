"""Open3D 0.16 side of bench/compare_filters.sh; same modes and output as bench/filter_timer.cpp.

open3d_filters.py voxel FILE N LEAF | sor FILE N K STD | ror FILE N RADIUS MIN | knn FILE N K
prints "MEDIAN_SECONDS COUNT [CHECK]" over N runs on FILE's finite points. Open3D parallelises
these calls with OpenMP over all cores. For k-nearest over every point the fastest Open3D call is
the tensor API's NearestNeighborSearch (knn_index + knn_search over all points at once, in C++);
a Python loop over KDTreeFlann.search_knn_vector_3d pays interpreter overhead per point, and
compute_nearest_neighbor_distance is fixed at k = 2.
"""
import sys

import numpy as np
import open3d as o3d

from timing import median_seconds


def main():
    mode, path, runs = sys.argv[1], sys.argv[2], int(sys.argv[3])
    a = float(sys.argv[4])
    b = float(sys.argv[5]) if len(sys.argv) > 5 else 0.0
    cloud = o3d.io.read_point_cloud(path, remove_nan_points=True, remove_infinite_points=True)
    result = {"count": 0, "check": 0.0}

    if mode == "voxel":
        def run():
            result["count"] = len(cloud.voxel_down_sample(a).points)
    elif mode == "sor":
        def run():
            result["count"] = len(cloud.remove_statistical_outlier(int(a), b)[1])
    elif mode == "ror":
        def run():
            # nb_points counts the other points within the radius (Open3D's search includes the
            # point itself and keeps it when the total exceeds nb_points), as PCL's and ours do.
            result["count"] = len(cloud.remove_radius_outlier(int(b), a)[1])
    elif mode == "knn":
        positions = o3d.core.Tensor(np.asarray(cloud.points), dtype=o3d.core.Dtype.Float32)

        def run():
            nns = o3d.core.nns.NearestNeighborSearch(positions)
            nns.knn_index()
            indices, distances = nns.knn_search(positions, int(a))
            result["count"] = int(indices.shape[0] * indices.shape[1])
            result["distances"] = distances
    else:
        sys.exit(2)
    seconds = median_seconds(runs, run)
    if mode == "knn":
        result["check"] = float(result["distances"].numpy().astype(np.float64).sum())
    print(f"{seconds:.6f} {result['count']} {result['check']:.6e}")


if __name__ == "__main__":
    main()
