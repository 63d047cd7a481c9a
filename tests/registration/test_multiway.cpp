// Multiway registration of simulated partial scans whose sensor poses are known: perturbed
// initial poses come back to the truth; a pluggable pairwise step; failed pairs dropped; bad
// input refused; the same bits whatever the thread count.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/core/transform.hpp"
#include "cloudforge/registration/multiway.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "cloudforge/synth/range_scanner.hpp"

namespace cloudforge {
namespace {

Eigen::Isometry3d pose(double degrees, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::AngleAxisd(degrees * M_PI / 180, axis.normalized()).matrix();
  p.translation() = t;
  return p;
}

struct Scans {
  std::vector<PointCloud> scans;         // each in its sensor's frame
  std::vector<Eigen::Isometry3d> truth;  // sensor -> world
  std::vector<Eigen::Isometry3d> start;  // truth off by `degrees` and `metres`, seeded
};

Scans sample_scans(std::size_t count, double degrees, double metres) {
  Scans s;
  s.truth = sample_scene_viewpoints(count);
  std::mt19937 rng(21);
  std::normal_distribution<double> g(0, 1);
  auto unit = [&] { return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized(); };
  for (std::size_t k = 0; k < count; ++k) {
    RangeScanOptions o{.width = 160, .height = 120, .seed = k + 1, .sensor_to_world = s.truth[k]};
    PointCloud scan = scan_sample_scene(o);
    transform_in_place(scan, s.truth[k].inverse());
    s.scans.push_back(std::move(scan));
    s.start.push_back(s.truth[k] * pose(degrees, unit(), metres * unit()));
  }
  return s;
}

struct Errors {
  double rotation_deg = 0, translation = 0;
};

// The worst error of the poses relative to scan 0 (the gauge is arbitrary).
Errors worst_relative_error(const std::vector<Eigen::Isometry3d>& poses,
                            const std::vector<Eigen::Isometry3d>& truth) {
  Errors e;
  for (std::size_t i = 1; i < truth.size(); ++i) {
    const Eigen::Isometry3d got = poses[0].inverse() * poses[i];
    const Eigen::Isometry3d want = truth[0].inverse() * truth[i];
    e.rotation_deg = std::max(
        e.rotation_deg,
        Eigen::AngleAxisd(got.rotation().transpose() * want.rotation()).angle() * 180 / M_PI);
    e.translation = std::max(e.translation, (got.translation() - want.translation()).norm());
  }
  return e;
}

// A pairwise step plugged in from outside: point-to-plane Gauss-Newton on the scanner's normals
// (every second source point), over correspondence distances shrinking from 0.4 m to 2.5 cm.
PairwiseRegistration point_to_plane() {
  return [](const PointCloud& source, const PointCloud& target, const Eigen::Isometry3d& guess) {
    const KdTree tree(target.points);
    Eigen::Isometry3d t = guess;
    for (double distance : {0.4, 0.2, 0.1, 0.05, 0.025}) {
      for (int it = 0; it < 30; ++it) {
        Eigen::Matrix<double, 6, 6> jtj = Eigen::Matrix<double, 6, 6>::Zero();
        Vector6d jtr = Vector6d::Zero();
        std::vector<Neighbor> nearest;
        for (std::size_t i = 0; i < source.size(); i += 2) {
          if (!is_finite(source.points[i])) continue;
          const Eigen::Vector3d x = t * source.points[i].cast<double>();
          tree.knn(x.cast<float>(), 1, nearest);
          if (nearest.empty() || nearest[0].squared_distance > distance * distance) continue;
          const Eigen::Vector3d q = target.points[nearest[0].index].cast<double>();
          const Eigen::Vector3d n = target.normals[nearest[0].index].cast<double>();
          Vector6d j;
          j << x.cross(n), n;
          jtj += j * j.transpose();
          jtr += j * n.dot(x - q);
        }
        const Vector6d d = jtj.ldlt().solve(-jtr);
        Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
        if (d.head<3>().norm() > 0) {
          step.linear() = Eigen::AngleAxisd(d.head<3>().norm(), d.head<3>().normalized()).matrix();
        }
        step.translation() = d.tail<3>();
        t = step * t;
        if (d.norm() < 1e-6) break;
      }
    }
    t.linear() = Eigen::Quaterniond(t.rotation()).normalized().matrix();  // stay rigid
    const IcpResult score = estimate_icp(source, target,
                                         {.initial = SimilarityTransform::from_rigid(t),
                                          .max_correspondence_distance = 0.05,
                                          .max_iterations = 0});
    PairwiseResult r{.transform = t,
                     .information = estimate_information_matrix(source, target, t, 0.05),
                     .fitness = score.fitness,
                     .inlier_rmse = score.inlier_rmse,
                     .ok = true};
    return r;
  };
}

TEST(Multiway, PerturbedScansComeBackToTheirTruePoses) {
  const Scans s = sample_scans(6, 3.0, 0.03);
  const Errors before = worst_relative_error(s.start, s.truth);
  MultiwayOptions o{.initial_poses = s.start};
  o.icp.max_correspondence_distance = 0.05;
  const MultiwayResult r = register_multiway(s.scans, o, point_to_plane());
  const Errors after = worst_relative_error(r.poses, s.truth);
  // Reached: 0.006 degree and 1.0 mm from a start 5.2 degrees and 12 cm off.
  EXPECT_LT(after.rotation_deg, 0.05) << "start: " << before.rotation_deg;
  EXPECT_LT(after.translation, 0.003) << "start: " << before.translation;
  EXPECT_TRUE(r.graph.converged);
  std::size_t loops = 0;
  for (const MultiwayEdge& e : r.edges) {
    EXPECT_EQ(e.status, MultiwayEdgeStatus::Kept) << e.from << "->" << e.to;
    EXPECT_GT(e.pairwise.fitness, 0.5);
    loops += e.loop_closure;
  }
  EXPECT_GT(loops, 0u);
  EXPECT_EQ(r.poses[0].matrix(), s.start[0].matrix());  // the reference keeps its pose
}

TEST(Multiway, AWrongPairIsPrunedAndTheRestStillAgree) {
  const Scans s = sample_scans(5, 2.0, 0.02);
  const PairwiseRegistration good = point_to_plane();
  // The 0 -> 3 loop closure comes back 15 degrees and 30 cm off, with a confident score.
  const PairwiseRegistration bad = [&](const PointCloud& src, const PointCloud& tgt,
                                       const Eigen::Isometry3d& guess) {
    PairwiseResult r = good(src, tgt, guess);
    if (&src == &s.scans[0] && &tgt == &s.scans[3]) {
      r.transform = pose(15, {0, 0, 1}, {0.3, 0, 0}) * r.transform;
    }
    return r;
  };
  const MultiwayResult r = register_multiway(s.scans, {.initial_poses = s.start}, bad);
  for (const MultiwayEdge& e : r.edges) {
    const bool wrong = e.from == 0 && e.to == 3;
    EXPECT_EQ(e.status, wrong ? MultiwayEdgeStatus::Pruned : MultiwayEdgeStatus::Kept)
        << e.from << "->" << e.to;
  }
  const Errors after = worst_relative_error(r.poses, s.truth);
  EXPECT_LT(after.rotation_deg, 0.05);  // reached: 0.003 degree, 1.0 mm
  EXPECT_LT(after.translation, 0.003);
}

TEST(Multiway, TheDefaultStepIsPointToPointIcp) {
  const Scans s = sample_scans(3, 0.5, 0.01);
  MultiwayOptions o{.initial_poses = s.start};
  o.icp.max_correspondence_distance = 0.1;
  const MultiwayResult r = register_multiway(s.scans, o);
  const MultiwayResult explicit_icp = register_multiway(s.scans, o, icp_pairwise(o.icp));
  for (std::size_t i = 0; i < s.scans.size(); ++i) {
    EXPECT_EQ(r.poses[i].matrix(), explicit_icp.poses[i].matrix());
  }
  // Point-to-point ICP slides slowly along the floor and the wall: it corrects the rotation
  // (0.43 -> 0.19 degree) but leaves the worst translation error (2.2 cm) where it was, far
  // from the point-to-plane step's millimetre.
  const Errors before = worst_relative_error(s.start, s.truth);
  const Errors after = worst_relative_error(r.poses, s.truth);
  EXPECT_LT(after.rotation_deg, 0.6 * before.rotation_deg);
  EXPECT_LT(after.translation, before.translation + 1e-3);
  for (const MultiwayEdge& e : r.edges) EXPECT_EQ(e.status, MultiwayEdgeStatus::Kept);
}

TEST(Multiway, PairsThatFailAreDroppedAndTheirScansKeepTheirStart) {
  const Scans s = sample_scans(3, 0.0, 0.0);
  // A pairwise step that fails for any pair involving scan 2.
  const PairwiseRegistration fake = [&](const PointCloud& src, const PointCloud& tgt,
                                        const Eigen::Isometry3d& guess) {
    PairwiseResult r;
    r.ok = &src != &s.scans[2] && &tgt != &s.scans[2];
    r.transform = guess;
    r.fitness = 1;
    r.information = Matrix6d::Identity();
    return r;
  };
  const MultiwayResult r = register_multiway(s.scans, {.initial_poses = s.start}, fake);
  for (const MultiwayEdge& e : r.edges) {
    const bool touches_2 = e.from == 2 || e.to == 2;
    EXPECT_EQ(e.status, touches_2 ? MultiwayEdgeStatus::Dropped : MultiwayEdgeStatus::Kept);
  }
  EXPECT_EQ(r.graph.unconnected_nodes, std::vector<std::size_t>{2});
  EXPECT_EQ(r.poses[2].matrix(), s.start[2].matrix());
}

TEST(Multiway, BadInputIsRefused) {
  const Scans s = sample_scans(2, 0.0, 0.0);
  EXPECT_THROW(register_multiway(std::span(s.scans).first(1)), InvalidArgument);
  EXPECT_THROW(register_multiway(s.scans, {.initial_poses = {Eigen::Isometry3d::Identity()}}),
               InvalidArgument);
  std::vector<Eigen::Isometry3d> scaled = s.start;
  scaled[1].linear() *= 3;
  EXPECT_THROW(register_multiway(s.scans, {.initial_poses = scaled}), InvalidArgument);
  EXPECT_THROW(register_multiway(s.scans, {.min_fitness = 2}), InvalidArgument);
  MultiwayOptions similarity;
  similarity.icp.with_scale = true;
  EXPECT_THROW(register_multiway(s.scans, similarity), InvalidArgument);
}

TEST(Multiway, SameBitsWhateverTheThreadCount) {
  const Scans s = sample_scans(3, 1.0, 0.02);
  MultiwayOptions o{.initial_poses = s.start};
  o.icp.max_correspondence_distance = 0.15;
  set_thread_limit(1);
  const MultiwayResult one = register_multiway(s.scans, o);
  set_thread_limit(4);
  const MultiwayResult four = register_multiway(s.scans, o);
  set_thread_limit(0);
  for (std::size_t i = 0; i < s.scans.size(); ++i) {
    EXPECT_EQ(one.poses[i].matrix(), four.poses[i].matrix());
  }
  EXPECT_EQ(one.graph.final_cost, four.graph.final_cost);
}

}  // namespace
}  // namespace cloudforge
