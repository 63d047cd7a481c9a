"""Open3D 0.16's version of pipelines/scan_to_model.json on the same scan files: per scan
statistical outliers and normals facing the scanner, pairwise FPFH + RANSAC at 5 cm (Open3D's
tutorial voxel: at 2 cm its RANSAC fails on this scene) then point-to-plane ICP at 5 and 2 cm, a pose graph over every pair (Open3D's multiway tutorial), fusion at 1 cm, radius outliers,
Poisson depth 8 trimmed by density (the same 0.1 x median rule) and by distance to the data
(6 cm, as mesh.trim_to_cloud), quadric simplification to 60000 faces (Poisson carries colours).
Usage: open3d_scan_to_model.py OUT_DIR SCAN.pcd... -> OUT_DIR/o3d_model.ply, o3d_poses.json;
prints the seconds from the first read to the mesh written."""
import json
import sys
import time

import numpy as np
import open3d as o3d

COARSE = 0.05  # global registration
VOXEL = 0.02  # finest ICP level, as the pipeline's registration voxel_size


def prepare(path):
    cloud = o3d.io.read_point_cloud(path)
    cloud, _ = cloud.remove_statistical_outlier(nb_neighbors=20, std_ratio=2.0)
    cloud.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(20))
    cloud.orient_normals_towards_camera_location(np.zeros(3))
    levels = []
    for voxel in (COARSE, VOXEL):
        down = cloud.voxel_down_sample(voxel)
        down.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2 * voxel, max_nn=30))
        down.orient_normals_towards_camera_location(np.zeros(3))
        levels.append(down)
    fpfh = o3d.pipelines.registration.compute_fpfh_feature(
        levels[0], o3d.geometry.KDTreeSearchParamHybrid(radius=5 * COARSE, max_nn=100))
    return cloud, levels, fpfh


def register(source, target):
    reg = o3d.pipelines.registration
    glob = reg.registration_ransac_based_on_feature_matching(
        source[1][0], target[1][0], source[2], target[2], True, 1.5 * COARSE,
        reg.TransformationEstimationPointToPoint(False), 3,
        [reg.CorrespondenceCheckerBasedOnEdgeLength(0.9),
         reg.CorrespondenceCheckerBasedOnDistance(1.5 * COARSE)],
        reg.RANSACConvergenceCriteria(100000, 0.999))
    transform = glob.transformation
    for level, voxel in enumerate((COARSE, VOXEL)):
        transform = reg.registration_icp(source[1][level], target[1][level], 1.5 * voxel,
                                         transform,
                                         reg.TransformationEstimationPointToPlane()).transformation
    info = reg.get_information_matrix_from_point_clouds(source[1][1], target[1][1], 1.5 * VOXEL,
                                                        transform)
    return transform, info


def main():
    out, paths = sys.argv[1], sys.argv[2:]
    o3d.utility.random.seed(1)
    start = time.perf_counter()
    scans = [prepare(p) for p in paths]
    reg = o3d.pipelines.registration
    graph = reg.PoseGraph()
    odometry = np.identity(4)
    graph.nodes.append(reg.PoseGraphNode(odometry))
    for s in range(len(scans)):
        for t in range(s + 1, len(scans)):
            transform, info = register(scans[s], scans[t])
            if t == s + 1:
                odometry = transform @ odometry
                graph.nodes.append(reg.PoseGraphNode(np.linalg.inv(odometry)))
                graph.edges.append(reg.PoseGraphEdge(s, t, transform, info, uncertain=False))
            else:
                graph.edges.append(reg.PoseGraphEdge(s, t, transform, info, uncertain=True))
    reg.global_optimization(
        graph, reg.GlobalOptimizationLevenbergMarquardt(),
        reg.GlobalOptimizationConvergenceCriteria(),
        reg.GlobalOptimizationOption(max_correspondence_distance=1.5 * VOXEL,
                                     edge_prune_threshold=0.25, reference_node=0))
    merged = o3d.geometry.PointCloud()
    for scan, node in zip(scans, graph.nodes):
        merged += scan[0].transform(node.pose)
    merged = merged.voxel_down_sample(0.01)
    merged, _ = merged.remove_radius_outlier(nb_points=4, radius=0.1)
    mesh, density = o3d.geometry.TriangleMesh.create_from_point_cloud_poisson(merged, depth=8)
    density = np.asarray(density)
    mesh.remove_vertices_by_mask(density < 0.1 * np.median(density))
    tree = o3d.geometry.KDTreeFlann(merged)
    far = [tree.search_knn_vector_3d(v, 1)[2][0] > 0.06 ** 2 for v in np.asarray(mesh.vertices)]
    mesh.remove_vertices_by_mask(far)
    mesh = mesh.simplify_quadric_decimation(60000)
    o3d.io.write_triangle_mesh(out + "/o3d_model.ply", mesh)
    seconds = time.perf_counter() - start
    poses = [{"scan": f"scan {i}", "matrix": [float(x) for x in node.pose.flatten()]}
             for i, node in enumerate(graph.nodes)]
    with open(out + "/o3d_poses.json", "w") as f:
        json.dump({"frame": "scan_to_world", "poses": poses}, f)
    print(f"{seconds:.3f}")


if __name__ == "__main__":
    main()
