"""Open3D's side of bench/compare_rgbd_trajectory.sh: tracked RGB-D fusion of the frames in
SEQ_DIR/frames (rgbd_sequence_writer's) with what Open3D 0.16's Python offers, frame-to-frame
odometry chained: each frame registered to the last tracked one by compute_rgbd_odometry
(hybrid Jacobian, its default OdometryOption: 20/10/5 iterations, depth difference 0.03 m, depth
up to 4 m), seeded by the motion of the frame before (constant velocity, as ours), then by no
motion if that fails (SEED=identity: no motion only). A frame whose odometry fails is left out
and the next one is registered to the same reference (as ours). Each tracked frame is
integrated into a ScalableTSDFVolume (RGB8 colour, its default blocks of 16^3 and allocation
stride 4) at VOXEL and TRUNC, depth_trunc MAX_DEPTH. Writes the trajectory (camera -> world, the
first camera at identity; 4x4 text blocks named by the depth file) to TRAJ and the mesh to
MESH. Prints "READ_S TRACK_S INTEGRATE_S EXTRACT_S FRAMES LOST": the seconds spent reading the
images (and making the RGBD images), in odometry, in integration, and meshing.
Usage: open3d_rgbd_trajectory.py SEQ_DIR VOXEL TRUNC MAX_DEPTH TRAJ MESH [SEED]"""
import glob
import sys
import time

import numpy as np
import open3d as o3d


def write_trajectory(path, names, poses):
    with open(path, "w") as out:
        out.write("# camera -> world poses: a row-major 4x4 per frame (Open3D)\n")
        for name, pose in zip(names, poses):
            out.write(f"scan {name}\n")
            for row in pose:
                out.write(" ".join(repr(float(v)) for v in row) + "\n")


def main():
    seq, voxel, trunc, max_depth = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
    traj_out, mesh_out = sys.argv[5], sys.argv[6]
    constant_velocity = len(sys.argv) <= 7 or sys.argv[7] != "identity"
    intrinsic = o3d.io.read_pinhole_camera_intrinsic(f"{seq}/intrinsics.json")
    depth_files = sorted(glob.glob(f"{seq}/frames/*_depth.png"))
    colour_files = sorted(glob.glob(f"{seq}/frames/*_rgb.png"))
    odometry = o3d.pipelines.odometry
    jacobian = odometry.RGBDOdometryJacobianFromHybridTerm()
    option = odometry.OdometryOption()
    volume = o3d.pipelines.integration.ScalableTSDFVolume(
        voxel_length=voxel, sdf_trunc=trunc, color_type=o3d.pipelines.integration.TSDFVolumeColorType.RGB8)
    read_s = track_s = integrate_s = 0.0
    names, poses = [], []
    reference = None  # the last tracked frame's intensity RGBD image
    motion = np.identity(4)  # the last tracked frame's motion (source -> target)
    lost = 0
    for depth_file, colour_file in zip(depth_files, colour_files):
        t0 = time.perf_counter()
        depth = o3d.io.read_image(depth_file)
        colour = o3d.io.read_image(colour_file)
        grey = o3d.geometry.RGBDImage.create_from_color_and_depth(
            colour, depth, depth_scale=1000.0, depth_trunc=max_depth, convert_rgb_to_intensity=True)
        rgb = o3d.geometry.RGBDImage.create_from_color_and_depth(
            colour, depth, depth_scale=1000.0, depth_trunc=max_depth, convert_rgb_to_intensity=False)
        t1 = time.perf_counter()
        read_s += t1 - t0
        if reference is None:
            pose = np.identity(4)
        else:
            guesses = [motion, np.identity(4)] if constant_velocity else [np.identity(4)]
            ok = False
            for guess in guesses:
                ok, step, _ = odometry.compute_rgbd_odometry(grey, reference, intrinsic, guess, jacobian, option)
                if ok:
                    break
            t2 = time.perf_counter()
            track_s += t2 - t1
            t1 = t2
            if not ok:
                lost += 1
                continue
            motion = np.asarray(step)
            pose = poses[-1] @ motion
        volume.integrate(rgb, intrinsic, np.linalg.inv(pose))
        integrate_s += time.perf_counter() - t1
        reference = grey
        names.append(depth_file)
        poses.append(pose)
    t0 = time.perf_counter()
    mesh = volume.extract_triangle_mesh()
    extract_s = time.perf_counter() - t0
    o3d.io.write_triangle_mesh(mesh_out, mesh)
    write_trajectory(traj_out, names, poses)
    print(f"{read_s:.6f} {track_s:.6f} {integrate_s:.6f} {extract_s:.6f} {len(depth_files)} {lost}")


if __name__ == "__main__":
    main()
