// Registration stages: two scans aligned (registration.icp from a guess, registration.global
// without one), many merged into one model (registration.multiway), poses applied
// (registration.apply). A result that fails the trust checks fails the stage unless accept_weak.
#include "cloudforge/core/transform.hpp"
#include "cloudforge/io/poses.hpp"
#include "cloudforge/pipeline/registry.hpp"
#include "cloudforge/registration/merge_scans.hpp"
#include "cloudforge/registration/register_pair.hpp"
#include "pipeline/stage_helpers.hpp"

namespace cloudforge::pipeline {
namespace {

using detail::bound_stage;

struct PairStageOptions {
  double voxel_size = 0;  // metres, the finest ICP level; 0 = from the clouds
  IcpMetric metric = IcpMetric::Symmetric;
  RobustKernel kernel = RobustKernel::Tukey;
  bool accept_weak = false;
  bool rotation_search = true;
  std::string transform_out;  // a 4x4 text file for the source -> target transform; "" = none
};
struct IcpStageOptions : PairStageOptions {
  Eigen::Isometry3d initial = Eigen::Isometry3d::Identity();
};
struct GlobalStageOptions : PairStageOptions {
  std::uint64_t seed = 1;
};

template <class Options>
void add_pair_params(StageParams<Options>& p) {
  p.add("voxel_size", &PairStageOptions::voxel_size, "m",
        "Finest level of the ICP pyramid (0 = from the clouds' spacing and size)")
      .at_least(0);
  p.add("metric", &PairStageOptions::metric, kIcpMetricNames,
        "ICP metric; all but point_to_point and generalized need normals (estimated when "
        "missing)");
  p.add("kernel", &PairStageOptions::kernel, kRobustKernelNames,
        "Robust kernel; its scale follows the residuals");
  p.add("accept_weak", &PairStageOptions::accept_weak, "",
        "Keep a result that fails the trust checks (a warning instead of a failure)");
  p.add("rotation_search", &PairStageOptions::rotation_search, "",
        "When the first result fails the trust checks, search turned starts for a better basin "
        "(about 1 s more on 20k-point scans)");
  p.add("transform_out", &PairStageOptions::transform_out, "",
        "Write the source -> target 4x4 to this text file (empty = do not)");
}

// Runs the pair registration and turns its verdict into the stage's outcome.
Data run_pair(const std::vector<Data>& in, const PairStageOptions& o,
              const std::optional<SimilarityTransform>& initial, std::uint64_t seed,
              StageContext& ctx) {
  PairRegistrationOptions options{.initial = initial,
                                  .voxel_size = o.voxel_size,
                                  .metric = o.metric,
                                  .kernel = o.kernel,
                                  .seed = seed,
                                  .search_rotations = o.rotation_search};
  const PointCloud& source = *in.at(0).cloud;
  const PairRegistration r = register_pair(source, *in.at(1).cloud, options, ctx.progress);
  std::string why;
  for (const std::string& s : r.trust.reasons) why += (why.empty() ? "" : "; ") + s;
  if (!r.trust.trusted) {
    if (!o.accept_weak) throw Error("the registration cannot be trusted: " + why);
    detail::warn(ctx, "kept an untrusted registration (accept_weak): " + why);
  }
  ctx.progress.update(1, "fitness " + std::to_string(r.fine.fitness) + ", inlier RMSE " +
                             std::to_string(r.fine.inlier_rmse) + " m");
  if (!o.transform_out.empty()) {
    const ScanPose pose{"source", r.transform.rigid()};
    write_pose_text(o.transform_out, {&pose, 1}, {.force = true});
  }
  PointCloud aligned = source;
  transform_in_place(aligned, r.transform);
  return Data::of(std::move(aligned));
}

StageDefinition icp_stage() {
  StageParams<IcpStageOptions> p;
  add_pair_params(p);
  p.add("initial", &IcpStageOptions::initial, "", "Source -> target guess (rigid 4x4, row-major)");
  StageDefinition s = bound_stage(
      "registration.icp",
      "Fine registration of the source onto the target from a guess: multi-scale robust ICP; "
      "outputs the source moved onto the target",
      std::move(p), [](const std::vector<Data>& in, const IcpStageOptions& o, StageContext& ctx) {
        Eigen::Isometry3d guess = o.initial;
        SimilarityTransform t;
        t.rotation = guess.linear();
        t.translation = guess.translation();
        return run_pair(in, o, t, 1, ctx);
      });
  s.inputs = {{"source", kPointCloud, false}, {"target", kPointCloud, false}};
  s.output_files = {"transform_out"};
  return s;
}

StageDefinition global_stage() {
  StageParams<GlobalStageOptions> p;
  add_pair_params(p);
  p.add("seed", &GlobalStageOptions::seed, "", "Seed of the RANSAC draws");
  StageDefinition s = bound_stage(
      "registration.global",
      "Registration without a guess: FPFH + RANSAC, then multi-scale robust ICP; outputs the "
      "source moved onto the target",
      std::move(p),
      [](const std::vector<Data>& in, const GlobalStageOptions& o, StageContext& ctx) {
        return run_pair(in, o, std::nullopt, o.seed, ctx);
      });
  s.inputs = {{"source", kPointCloud, false}, {"target", kPointCloud, false}};
  s.output_files = {"transform_out"};
  return s;
}

struct MultiwayStageOptions {
  bool global = true;  // the scans' frames are unrelated (false: roughly aligned already)
  double voxel_size = 0;
  double fuse_voxel_size = 0;
  bool accept_weak = false;
  std::string poses_out;  // a JSON pose file (scan_to_world); "" = none
};

StageDefinition multiway_stage() {
  StageParams<MultiwayStageOptions> p;
  p.add("global", &MultiwayStageOptions::global, "",
        "The scans' frames are unrelated: every pair is registered without a guess (false: "
        "they are roughly aligned already and ICP refines)");
  p.add("voxel_size", &MultiwayStageOptions::voxel_size, "m",
        "Finest registration level (0 = from the scans)")
      .at_least(0);
  p.add("fuse_voxel_size", &MultiwayStageOptions::fuse_voxel_size, "m",
        "Voxel of the fused model (0 = the registration voxel)")
      .at_least(0);
  p.add("accept_weak", &MultiwayStageOptions::accept_weak, "",
        "Keep a model in which some scans could not be linked (a warning instead of a failure)");
  p.add("poses_out", &MultiwayStageOptions::poses_out, "",
        "Write each scan's pose (scan -> model) to this JSON file (empty = do not)");
  StageDefinition s = bound_stage(
      "registration.multiway",
      "Many scans to one model: pairs registered, a pose graph with loop closures (outliers "
      "pruned), scans fused by voxel with each point's scan index (field \"scan\")",
      std::move(p),
      [](const std::vector<Data>& in, const MultiwayStageOptions& o, StageContext& ctx) {
        std::vector<PointCloud> scans;
        for (const Data& d : in) scans.push_back(*d.cloud);
        MergedScans m = merge_scans(
            scans,
            {.global = o.global, .voxel_size = o.voxel_size, .fuse_voxel_size = o.fuse_voxel_size},
            ctx.progress);
        if (!m.unconnected.empty()) {
          std::string which;
          for (std::size_t i : m.unconnected)
            which += (which.empty() ? "" : ", ") + std::to_string(i);
          const std::string why = "scan(s) " + which + " could not be linked to scan 0";
          if (!o.accept_weak) throw Error("the merge cannot be trusted: " + why);
          detail::warn(ctx, "kept an untrusted merge (accept_weak): " + why);
        }
        if (!o.poses_out.empty()) {
          std::vector<ScanPose> poses;
          for (std::size_t i = 0; i < m.poses.size(); ++i) {
            poses.push_back({"scan " + std::to_string(i), m.poses[i]});
          }
          write_pose_json(o.poses_out, poses);  // a read-only file is refused, as for OUT
        }
        return Data::of(std::move(m.model));
      });
  s.inputs = {{"in", kPointCloud, true}};
  s.adds_attributes = {"scan"};
  s.output_files = {"poses_out"};
  return s;
}

struct ApplyStageOptions {
  std::string poses;                 // a pose file, JSON or 4x4 text
  std::string scan;                  // the pose of this name; "" = by index
  std::optional<std::size_t> index;  // the pose at this position; unset with no scan = the only one
};

ScanPose pick_pose(const ApplyStageOptions& o) {
  const std::vector<ScanPose> all = read_pose_file(o.poses);
  if (!o.scan.empty()) {
    for (const ScanPose& p : all) {
      if (p.scan == o.scan) return p;
    }
    throw InvalidArgument("scan", "'" + o.scan + "' is not in " + o.poses);
  }
  if (o.index) {
    if (*o.index >= all.size()) {
      throw InvalidArgument("index", std::to_string(*o.index) + " is past the " +
                                         std::to_string(all.size()) + " poses of " + o.poses);
    }
    return all[*o.index];
  }
  if (all.size() != 1) {
    throw InvalidArgument("scan", o.poses + " holds " + std::to_string(all.size()) +
                                      " poses: name one (scan) or give its index");
  }
  return all[0];
}

StageDefinition apply_stage() {
  StageParams<ApplyStageOptions> p;
  p.add_path("poses", &ApplyStageOptions::poses,
             "Pose file: .json (registration.multiway's) or 4x4 text blocks");
  p.add("scan", &ApplyStageOptions::scan, "", "Name of the pose to apply (empty = by index)");
  p.add("index", &ApplyStageOptions::index, "", "Position of the pose in the file (-1 = unset)");
  return detail::cloud_filter("registration.apply", "Move a cloud by a pose from a pose file",
                              std::move(p),
                              [](const PointCloud& c, const ApplyStageOptions& o, StageContext&) {
                                PointCloud out = c;
                                transform_in_place(out, pick_pose(o).pose);
                                return out;
                              });
}

}  // namespace

void register_registration_stages(StageRegistry& r) {
  r.add(icp_stage());
  r.add(global_stage());
  r.add(multiway_stage());
  r.add(apply_stage());
}

}  // namespace cloudforge::pipeline
