"""Open3D 0.16 side of bench/compare_io.sh: median seconds of N read_point_cloud(FILE)."""
import sys
import time

import open3d as o3d

path, runs = sys.argv[1], int(sys.argv[2])
times, points = [], 0
for _ in range(runs):
    start = time.perf_counter()
    cloud = o3d.io.read_point_cloud(path)
    times.append(time.perf_counter() - start)
    points = len(cloud.points)
times.sort()
print(f"{times[len(times) // 2]:.6f} {points}")
