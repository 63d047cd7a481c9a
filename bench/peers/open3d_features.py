"""Open3D 0.16's side of bench/compare_features.sh (run with /usr/bin/python3):
  open3d_features.py normals FILE K RUNS OUT.f32   median s of estimate_normals (kNN)
  open3d_features.py fpfh FILE RADIUS RUNS         median s of compute_fpfh_feature (file normals)
Times include building the search tree; normals are written as float32 triples."""
import sys
import time

import numpy as np
import open3d as o3d


def median_seconds(runs, f):
    t = []
    for _ in range(runs):
        start = time.perf_counter()
        f()
        t.append(time.perf_counter() - start)
    return sorted(t)[len(t) // 2]


def main():
    mode, path = sys.argv[1], sys.argv[2]
    pcd = o3d.io.read_point_cloud(path)
    if mode == "normals":
        k, runs, out = int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
        pts = o3d.geometry.PointCloud(pcd.points)  # no input normals to orient by

        def run():
            pts.normals = o3d.utility.Vector3dVector()
            pts.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(k))

        print("%.6f" % median_seconds(runs, run))
        np.asarray(pts.normals, dtype=np.float32).tofile(out)
    elif mode == "fpfh":
        radius, runs = float(sys.argv[3]), int(sys.argv[4])
        param = o3d.geometry.KDTreeSearchParamRadius(radius)
        print("%.6f" % median_seconds(runs, lambda: o3d.pipelines.registration.compute_fpfh_feature(pcd, param)))
    else:
        sys.exit(2)


if __name__ == "__main__":
    main()
