"""Open3D 0.16's side of bench/compare_registration.sh (run with /usr/bin/python3):

  open3d_registration.py DIR METHOD [--max-corr F] [--iterations N] [--rel-eps E] [--normal-k K]
                         [--voxel F] [--ransac-iterations N]

runs METHOD on every trial of DIR/trials.txt and prints `id seconds m[16]` (source -> target,
row-major). Distances are fractions of each trial's source bbox diagonal D; the options mean what
they mean in bench/peers/pcl_registration.cpp. Methods:
  icp             registration_icp, TransformationEstimationPointToPoint, from the guess
  icp_plane       registration_icp, TransformationEstimationPointToPlane, target normals by
                  estimate_normals (kNN normal-k)
  icp_multiscale  point-to-plane with TukeyLoss over a voxel pyramid: voxel 4, 2, 1 x max-corr / 2
                  then the full clouds, correspondence distance 8, 4, 2, 1 x max-corr, Tukey's k
                  equal to it (the strongest plain Open3D setup we know)
  gicp            registration_generalized_icp, covariances by estimate_covariances (kNN normal-k)
  ransac          guess ignored: voxel_down_sample voxel, normals radius 2 voxel (max 30), FPFH
                  radius 5 voxel (max 100), registration_ransac_based_on_feature_matching (3
                  points, checkers: edge length 0.9 and distance 1.5 voxel, ransac-iterations,
                  confidence 0.999), then icp_plane
  fgr             guess ignored: the same features, registration_fgr_based_on_feature_matching
                  (correspondence distance 0.5 voxel), then icp_plane
ICP stops after `iterations` or when fitness and RMSE change by less than rel-eps relative.
Seconds cover normals, features, trees and registration, not reading. Normals are flipped to agree
with the file's normals where it has them, else toward the origin (as PCL's)."""
import sys
import time

import numpy as np
import open3d as o3d

reg = o3d.pipelines.registration
KDTree = o3d.geometry.KDTreeSearchParamKNN
Hybrid = o3d.geometry.KDTreeSearchParamHybrid
OPTIONS = {"--max-corr": 0.02, "--iterations": 100, "--rel-eps": 1e-6, "--normal-k": 20,
           "--voxel": 0.02, "--ransac-iterations": 100000}


def load(path):
    """Points only, plus the file's normals (or none) to orient estimated ones by."""
    pcd = o3d.io.read_point_cloud(path)
    pts = o3d.geometry.PointCloud(pcd.points)
    return pts, (np.asarray(pcd.normals) if pcd.has_normals() else None)


def estimate_normals(pcd, prior, param):
    pcd.normals = o3d.utility.Vector3dVector()  # no orientation from earlier normals
    pcd.estimate_normals(param)
    n = np.asarray(pcd.normals)
    if prior is None:
        flip = np.einsum("ij,ij->i", n, np.asarray(pcd.points)) > 0  # toward the origin
    else:
        flip = np.einsum("ij,ij->i", n, prior) < 0
    n[flip] *= -1


def criteria(p, iterations=None):
    return reg.ICPConvergenceCriteria(p["--rel-eps"], p["--rel-eps"], iterations or p["--iterations"])


def icp_plane(src, tgt, tgt_prior, guess, p, d):
    estimate_normals(tgt, tgt_prior, KDTree(p["--normal-k"]))
    return reg.registration_icp(src, tgt, p["--max-corr"] * d, guess,
                                reg.TransformationEstimationPointToPlane(), criteria(p)).transformation


def multiscale(src, tgt, tgt_prior, guess, p, d):
    m = guess
    for scale in (4, 2, 1, 0.5):
        corr = scale * p["--max-corr"] * d
        if scale == 0.5:
            s, t, t_prior = src, tgt, tgt_prior
        else:
            s, t = src.voxel_down_sample(corr / 4), tgt.voxel_down_sample(corr / 4)
            t_prior = None  # downsampled: orientation does not matter to point-to-plane
        estimate_normals(t, t_prior, KDTree(p["--normal-k"]))
        estimation = reg.TransformationEstimationPointToPlane(reg.TukeyLoss(k=corr / 2))
        m = reg.registration_icp(s, t, corr, m, estimation, criteria(p)).transformation
    return m


def features(pcd, prior, v):
    if prior is not None:
        pcd = o3d.geometry.PointCloud(pcd.points)
        pcd.normals = o3d.utility.Vector3dVector(prior)  # averaged per voxel: the orientation prior
    down = pcd.voxel_down_sample(v)
    down_prior = np.asarray(down.normals).copy() if prior is not None else None
    estimate_normals(down, down_prior, Hybrid(radius=2 * v, max_nn=30))
    return down, reg.compute_fpfh_feature(down, Hybrid(radius=5 * v, max_nn=100))


def global_then_plane(method, src, src_prior, tgt, tgt_prior, p, d):
    v = p["--voxel"] * d
    s, fs = features(src, src_prior, v)
    t, ft = features(tgt, tgt_prior, v)
    if method == "ransac":
        checkers = [reg.CorrespondenceCheckerBasedOnEdgeLength(0.9),
                    reg.CorrespondenceCheckerBasedOnDistance(1.5 * v)]
        m = reg.registration_ransac_based_on_feature_matching(
            s, t, fs, ft, False, 1.5 * v, reg.TransformationEstimationPointToPoint(False), 3, checkers,
            reg.RANSACConvergenceCriteria(p["--ransac-iterations"], 0.999)).transformation
    else:
        option = reg.FastGlobalRegistrationOption(maximum_correspondence_distance=0.5 * v)
        m = reg.registration_fgr_based_on_feature_matching(s, t, fs, ft, option).transformation
    return icp_plane(src, tgt, tgt_prior, m, p, d)


def run(method, src, src_prior, tgt, tgt_prior, guess, p):
    d = np.linalg.norm(src.get_max_bound() - src.get_min_bound())
    if method == "icp":
        return reg.registration_icp(src, tgt, p["--max-corr"] * d, guess,
                                    reg.TransformationEstimationPointToPoint(), criteria(p)).transformation
    if method == "icp_plane":
        return icp_plane(src, tgt, tgt_prior, guess, p, d)
    if method == "icp_multiscale":
        return multiscale(src, tgt, tgt_prior, guess, p, d)
    if method == "gicp":
        for pcd in (src, tgt):
            pcd.estimate_covariances(KDTree(p["--normal-k"]))
        return reg.registration_generalized_icp(src, tgt, p["--max-corr"] * d, guess,
                                                reg.TransformationEstimationForGeneralizedICP(),
                                                criteria(p)).transformation
    if method in ("ransac", "fgr"):
        return global_then_plane(method, src, src_prior, tgt, tgt_prior, p, d)
    sys.exit("open3d_registration: unknown method " + method)


def main():
    folder, method = sys.argv[1], sys.argv[2]
    p = dict(OPTIONS)
    for key, value in zip(sys.argv[3::2], sys.argv[4::2]):
        if key not in p:
            sys.exit("open3d_registration: unknown option " + key)
        p[key] = type(p[key])(float(value))
    o3d.utility.random.seed(1)
    with open(folder + "/trials.txt") as trials:
        for line in trials:
            w = line.split()
            if not w:
                continue
            guess = np.array(w[4:20], dtype=float).reshape(4, 4)
            src, src_prior = load(folder + "/" + w[1])
            tgt, tgt_prior = load(folder + "/" + w[2])
            start = time.perf_counter()
            m = run(method, src, src_prior, tgt, tgt_prior, guess, p)
            seconds = time.perf_counter() - start
            print(w[0], "%.6f" % seconds, " ".join("%.9g" % x for x in np.asarray(m).ravel()), flush=True)


if __name__ == "__main__":
    main()
