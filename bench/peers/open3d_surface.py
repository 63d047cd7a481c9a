#!/usr/bin/python3
"""Open3D 0.16's side of bench/compare_surface.sh.

  open3d_surface.py make MESH N NOISE OUT.ply   N points uniform over MESH with their face normals,
                                                moved NOISE (fraction of the bbox diagonal,
                                                Gaussian sigma) along them; seed 1
  open3d_surface.py spacing IN.ply              mean distance to the nearest neighbour
  open3d_surface.py bpa IN.ply OUT.ply R...     create_from_point_cloud_ball_pivoting with the
                                                radii; prints the seconds it took
  open3d_surface.py poisson IN.ply OUT.ply DEPTH create_from_point_cloud_poisson at DEPTH
                                                (nothing trimmed); prints "SECONDS TRIANGLES"
"""
import sys
import time

import numpy as np
import open3d as o3d


def main():
    cmd = sys.argv[1]
    if cmd == "make":
        mesh = o3d.io.read_triangle_mesh(sys.argv[2])
        mesh.compute_triangle_normals()
        n, noise, out = int(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
        o3d.utility.random.seed(1)
        pcd = mesh.sample_points_uniformly(number_of_points=n, use_triangle_normal=True)
        if noise > 0:
            diag = np.linalg.norm(mesh.get_max_bound() - mesh.get_min_bound())
            rng = np.random.default_rng(1)
            p, nrm = np.asarray(pcd.points), np.asarray(pcd.normals)
            pcd.points = o3d.utility.Vector3dVector(
                p + rng.normal(0, noise * diag, (len(p), 1)) * nrm)
        o3d.io.write_point_cloud(out, pcd, write_ascii=False)
    elif cmd == "spacing":
        pcd = o3d.io.read_point_cloud(sys.argv[2])
        print(float(np.mean(pcd.compute_nearest_neighbor_distance())))
    elif cmd == "bpa":
        pcd = o3d.io.read_point_cloud(sys.argv[2])
        radii = o3d.utility.DoubleVector([float(r) for r in sys.argv[4:]])
        start = time.perf_counter()
        mesh = o3d.geometry.TriangleMesh.create_from_point_cloud_ball_pivoting(pcd, radii)
        seconds = time.perf_counter() - start
        o3d.io.write_triangle_mesh(sys.argv[3], mesh)
        print(f"{seconds:.4f} {len(mesh.triangles)}")
    elif cmd == "poisson":
        pcd = o3d.io.read_point_cloud(sys.argv[2])
        start = time.perf_counter()
        mesh, _ = o3d.geometry.TriangleMesh.create_from_point_cloud_poisson(
            pcd, depth=int(sys.argv[4]))
        seconds = time.perf_counter() - start
        o3d.io.write_triangle_mesh(sys.argv[3], mesh)
        print(f"{seconds:.4f} {len(mesh.triangles)}")
    else:
        raise SystemExit(f"unknown command {cmd}")


if __name__ == "__main__":
    main()
