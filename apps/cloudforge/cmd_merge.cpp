// `cloudforge merge SCAN... -o MODEL`: many scans registered into one frame (pairs, a pose graph
// with loop closures) and fused into one model whose points remember their scan.
#include <cstdio>
#include <memory>

#include "cli_context.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/io/poses.hpp"
#include "cloudforge/registration/merge_scans.hpp"
#include "registration_cli.hpp"
#include "write_flags.hpp"

namespace cloudforge::cli {
namespace {

struct MergeOptions {
  std::vector<std::string> scans;
  std::string output, poses_out, poses_text, events;
  bool rough = false, accept_weak = false;
  double voxel_size = 0, fuse_voxel_size = 0;
  WriteFlags write;
};

const char* status_name(MultiwayEdgeStatus s) {
  switch (s) {
    case MultiwayEdgeStatus::Kept:
      return "kept";
    case MultiwayEdgeStatus::Pruned:
      return "pruned";
    case MultiwayEdgeStatus::Dropped:
      return "dropped";
  }
  return "?";
}

void print_merge(const MergedScans& m, const MergeOptions& o, bool quiet) {
  if (quiet) return;
  std::size_t kept = 0, pruned = 0, dropped = 0;
  for (const MultiwayEdge& e : m.multiway.edges) {
    kept += e.status == MultiwayEdgeStatus::Kept;
    pruned += e.status == MultiwayEdgeStatus::Pruned;
    dropped += e.status == MultiwayEdgeStatus::Dropped;
  }
  std::printf("merge: %zu scans -> %s: %zu points (voxel %.4g m)\n", o.scans.size(),
              o.output.c_str(), m.model.size(), m.voxel_size);
  std::printf("  pairs: %zu kept, %zu pruned (loop closures that disagreed), %zu dropped\n", kept,
              pruned, dropped);
  for (const MultiwayEdge& e : m.multiway.edges) {
    std::printf("  %zu -> %zu  fitness %.3f  RMSE %.4g m  %s\n", e.from, e.to, e.pairwise.fitness,
                e.pairwise.inlier_rmse, status_name(e.status));
  }
}

}  // namespace

Runner add_merge_command(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<MergeOptions>();
  CLI::App* sub = app.add_subcommand(
      "merge", "Register many scans into one frame and fuse them into one model");
  sub->add_option("scans", o->scans, "Scans (two or more)")->required()->expected(2, -1);
  sub->add_option("-o,--output", o->output, "The fused model (each point's scan in field scan)")
      ->required();
  sub->add_option("--poses-out", o->poses_out, "Write each scan's pose (scan -> model) as JSON");
  sub->add_option("--poses-text", o->poses_text, "... and as 4x4 text blocks");
  sub->add_flag("--rough", o->rough,
                "The scans are roughly aligned already (ICP only; default: unrelated frames)");
  sub->add_option("--voxel-size", o->voxel_size, "Metres, the finest registration level (0 = auto)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e9));
  sub->add_option("--fuse-voxel-size", o->fuse_voxel_size,
                  "Metres, the voxel of the fused model (0 = the registration voxel)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e9));
  sub->add_flag("--accept-weak", o->accept_weak,
                "Write the model even if some scans could not be linked");
  sub->add_option("--events", o->events, "Write progress events (JSON lines) to this file");
  add_write_flags(sub, o->write);
  return [o, &global]() {
    check_outputs(o->scans, {{"--output", o->output},
                             {"--poses-out", o->poses_out},
                             {"--poses-text", o->poses_text},
                             {"--events", o->events}});
    const WriteOptions w = write_options(o->write, o->output, global);
    std::vector<PointCloud> scans;
    for (const std::string& s : o->scans) {
      scans.push_back(read_point_cloud(s));
      require_points(scans.back(), s);
    }
    EventFile events(o->events, "merge");
    ProgressBar bar("merge", global.quiet);
    const MergedScans m = merge_scans(
        scans,
        {.global = !o->rough, .voxel_size = o->voxel_size, .fuse_voxel_size = o->fuse_voxel_size},
        events.progress(bar.progress()));
    print_merge(m, *o, global.quiet);
    if (!m.unconnected.empty() && !o->accept_weak) {
      events.finish(false);
      std::string which;
      for (std::size_t i : m.unconnected) which += (which.empty() ? "" : ", ") + o->scans[i];
      throw Error("the merge cannot be trusted: no trusted pair links " + which + " to " +
                  o->scans[0] + " (--accept-weak writes the model anyway)");
    }
    std::vector<ScanPose> poses;
    for (std::size_t i = 0; i < scans.size(); ++i) poses.push_back({o->scans[i], m.poses[i]});
    if (!o->poses_out.empty()) write_pose_json(o->poses_out, poses, {.force = o->write.force});
    if (!o->poses_text.empty()) write_pose_text(o->poses_text, poses, {.force = o->write.force});
    write_point_cloud(o->output, m.model, w);
    events.finish(true);
    return 0;
  };
}

}  // namespace cloudforge::cli
