"""Open3D's side of bench/compare_odometry.sh: RGB-D odometry on the PNG frames odometry_timer
wrote into PNG_DIR (pairs 1 -> 0 and 2 -> 1 of the grabber frames, and the synthetic pair), with
compute_rgbd_odometry with its hybrid and colour-term Jacobians and its defaults (20/10/5
iterations, depth difference 0.03 m), depth limited to 4 m. Open3D 0.16's legacy odometry has no
point-to-plane Jacobian, and its tensor rgbd_odometry_multi_scale (which has) fails on Debian's
CPU build ("FilterBilateral with data type Float32 on device CPU:0 is not implemented"). Prints one line per pair and method:
  "PAIR METHOD SECONDS STATUS M00 ... M23" (the 3 x 4 source -> target matrix), SECONDS the
median of REPEATS calls on RGBD images made beforehand.
Usage: open3d_odometry.py PNG_DIR REPEATS"""
import sys

import numpy as np
import open3d as o3d

from timing import median_seconds

STAMPS = ["20121214T142255.814212", "20121214T142256.068683", "20121214T142256.332395"]
MAX_DEPTH = 4.0


def main():
    png_dir, repeats = sys.argv[1], int(sys.argv[2])
    # The grabber's calibration (rgbd/intrinsics.xml), also the synthetic pair's.
    intrinsic = o3d.camera.PinholeCameraIntrinsic(640, 480, 525.0, 525.0, 320.0, 240.0)
    pairs = [("real_1to0", f"frame_{STAMPS[1]}", f"frame_{STAMPS[0]}"),
             ("real_2to1", f"frame_{STAMPS[2]}", f"frame_{STAMPS[1]}"),
             ("synthetic", "synthetic_0", "synthetic_1")]
    for name, source, target in pairs:
        legacy = []
        for base in (source, target):
            depth = o3d.io.read_image(f"{png_dir}/{base}_depth.png")
            colour = o3d.io.read_image(f"{png_dir}/{base}_rgb.png")
            legacy.append(o3d.geometry.RGBDImage.create_from_color_and_depth(
                colour, depth, depth_scale=1000.0, depth_trunc=MAX_DEPTH, convert_rgb_to_intensity=True))
        option = o3d.pipelines.odometry.OdometryOption()
        option.depth_max = MAX_DEPTH
        odometry = o3d.pipelines.odometry
        runs = [(method, lambda j=jacobian: odometry.compute_rgbd_odometry(
            legacy[0], legacy[1], intrinsic, np.identity(4), j, option))
            for method, jacobian in (("hybrid", odometry.RGBDOdometryJacobianFromHybridTerm()),
                                     ("colour", odometry.RGBDOdometryJacobianFromColorTerm()))]
        for method, run in runs:
            out = []
            seconds = median_seconds(repeats, lambda: out.append(run()))
            result = out[-1]
            ok, matrix = result[0], np.asarray(result[1])
            values = " ".join(f"{v:.9f}" for v in matrix[:3, :].ravel())
            print(f"{name} {method} {seconds:.6f} {'tracked' if ok else 'lost'} {values}")


if __name__ == "__main__":
    main()
