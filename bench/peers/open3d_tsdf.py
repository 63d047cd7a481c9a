"""Open3D's side of bench/compare_tsdf.sh: ScalableTSDFVolume (RGB8 colour) fusing the three
grabber frames (PNG copies in PNG_DIR, identity poses) REPEATS times, the mesh written to OUT.ply.
STRIDE: depth_sampling_stride, the pixel step of block allocation (Open3D's default 4; 1 = every
pixel, as ours); UNIT: volume_unit_resolution, voxels per block edge (default 16; ours 8).
Prints "SECONDS_PER_FRAME EXTRACT_SECONDS VERTICES TRIANGLES".
Usage: open3d_tsdf.py PNG_DIR REPEATS VOXEL TRUNC MAX_DEPTH OUT.ply [STRIDE UNIT]"""
import sys
import time

import open3d as o3d

STAMPS = ["20121214T142255.814212", "20121214T142256.068683", "20121214T142256.332395"]


def main():
    png_dir, repeats = sys.argv[1], int(sys.argv[2])
    voxel, trunc, max_depth, out = float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5]), sys.argv[6]
    # The grabber's calibration (rgbd/intrinsics.xml): fx = fy = 525, principal point (320, 240).
    intrinsic = o3d.camera.PinholeCameraIntrinsic(640, 480, 525.0, 525.0, 320.0, 240.0)
    frames = []
    for stamp in STAMPS:
        depth = o3d.io.read_image(f"{png_dir}/frame_{stamp}_depth.png")
        colour = o3d.io.read_image(f"{png_dir}/frame_{stamp}_rgb.png")
        frames.append(o3d.geometry.RGBDImage.create_from_color_and_depth(
            colour, depth, depth_scale=1000.0, depth_trunc=max_depth, convert_rgb_to_intensity=False))
    stride, unit = (int(sys.argv[7]), int(sys.argv[8])) if len(sys.argv) > 8 else (4, 16)
    volume = o3d.pipelines.integration.ScalableTSDFVolume(
        voxel_length=voxel, sdf_trunc=trunc, color_type=o3d.pipelines.integration.TSDFVolumeColorType.RGB8,
        volume_unit_resolution=unit, depth_sampling_stride=stride)
    start = time.perf_counter()
    for _ in range(repeats):
        for rgbd in frames:
            volume.integrate(rgbd, intrinsic, [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    integrated = time.perf_counter()
    mesh = volume.extract_triangle_mesh()
    extracted = time.perf_counter()
    o3d.io.write_triangle_mesh(out, mesh)
    print(f"{(integrated - start) / (3 * repeats):.6f} {extracted - integrated:.6f} "
          f"{len(mesh.vertices)} {len(mesh.triangles)}")


if __name__ == "__main__":
    main()
