"""Open3D 0.16 side of bench/compare_simplify.sh; same arguments and output as
bench/simplify_timer.cpp's run mode.

open3d_simplify.py IN RATIO OUT RUNS: simplify_quadric_decimation to round(RATIO * faces)
triangles (its defaults: no error bound, boundary_weight 1.0), median time of RUNS calls, reading
excluded; writes OUT (PLY); prints "SECONDS FACES".
"""
import sys

import open3d as o3d

from timing import median_seconds


def main():
    path, ratio, out, runs = sys.argv[1], float(sys.argv[2]), sys.argv[3], int(sys.argv[4])
    mesh = o3d.io.read_triangle_mesh(path)
    target = max(1, round(ratio * len(mesh.triangles)))
    result = {}

    def run():
        result["mesh"] = mesh.simplify_quadric_decimation(target_number_of_triangles=target)

    seconds = median_seconds(runs, run)
    o3d.io.write_triangle_mesh(out, result["mesh"], write_ascii=False)
    print(f"{seconds:.6f} {len(result['mesh'].triangles)}")


if __name__ == "__main__":
    main()
