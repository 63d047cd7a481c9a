// `cloudforge register SRC TGT`: the rigid transform that puts SRC onto TGT, found without a
// guess (global then fine registration) or refined from --init, and whether it can be trusted.
#include <cstdio>
#include <fstream>
#include <memory>

#include "cli_context.hpp"
#include "cloudforge/core/error.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/io/poses.hpp"
#include "cloudforge/registration/register_pair.hpp"
#include "registration_cli.hpp"
#include "write_flags.hpp"

namespace cloudforge::cli {
namespace {

struct RegisterOptions {
  std::string source, target, init, output, transform_out, events;
  bool accept_weak = false, json = false, no_rotation_search = false;
  double voxel_size = 0;
  std::string metric = "symmetric", kernel = "tukey";
  std::uint64_t seed = 1;
  WriteFlags write;
};

SimilarityTransform read_guess(const std::string& path) {
  const std::vector<ScanPose> poses = read_pose_text(path);
  if (poses.size() != 1) {
    throw IoError(
        path, "expected one 4x4 matrix (source -> target), found " + std::to_string(poses.size()));
  }
  return SimilarityTransform::from_rigid(poses[0].pose);
}

}  // namespace

Runner add_register_command(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<RegisterOptions>();
  CLI::App* sub = app.add_subcommand(
      "register", "Align SOURCE to TARGET: global + fine registration, or fine from --init");
  sub->add_option("source", o->source, "Cloud to move")->required();
  sub->add_option("target", o->target, "Cloud it is aligned to")->required();
  sub->add_option("--init", o->init,
                  "4x4 text file, the source -> target guess (no global registration then)");
  sub->add_option("-o,--output", o->output, "Write the aligned source here");
  sub->add_option("--transform-out", o->transform_out, "Write the 4x4 source -> target here");
  sub->add_option("--voxel-size", o->voxel_size,
                  "Metres, the finest ICP level (0 = from the clouds' spacing and size)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e9));
  add_choice_option(sub, "--metric", o->metric, kIcpMetricNames, "ICP metric");
  add_choice_option(sub, "--kernel", o->kernel, kRobustKernelNames,
                    "Robust kernel (its scale follows the residuals)");
  sub->add_option("--seed", o->seed, "Seed of global registration")->capture_default_str();
  sub->add_flag("--accept-weak", o->accept_weak,
                "Keep a result that fails the trust checks (exit 0, outputs written)");
  sub->add_flag("--no-rotation-search", o->no_rotation_search,
                "Do not search turned starts when the first result fails the trust checks");
  sub->add_flag("--json", o->json, "Print the report as JSON");
  sub->add_option("--events", o->events, "Write progress events (JSON lines) to this file");
  add_write_flags(sub, o->write);
  return [o, &global]() {
    check_outputs(
        {o->source, o->target, o->init},
        {{"--output", o->output}, {"--transform-out", o->transform_out}, {"--events", o->events}});
    const WriteOptions w =
        o->output.empty() ? WriteOptions{} : write_options(o->write, o->output, global);
    PairRegistrationOptions options;
    if (!o->init.empty()) options.initial = read_guess(o->init);
    options.voxel_size = o->voxel_size;
    options.metric = value_named<IcpMetric>(kIcpMetricNames, o->metric).value();
    options.kernel = value_named<RobustKernel>(kRobustKernelNames, o->kernel).value();
    options.seed = o->seed;
    options.search_rotations = !o->no_rotation_search;
    const PointCloud source = read_point_cloud(o->source);
    const PointCloud target = read_point_cloud(o->target);
    require_points(source, o->source);
    require_points(target, o->target);
    EventFile events(o->events, "register");
    ProgressBar bar("register", global.quiet);
    const PairRegistration r =
        register_pair(source, target, options, events.progress(bar.progress()));
    print_pair_report(r, o->source, o->target, o->json);
    if (!r.trust.trusted && !o->accept_weak) {
      events.finish(false);
      throw untrusted_error(r.trust);
    }
    if (!o->transform_out.empty()) {
      const ScanPose pose{o->source, r.transform.rigid()};
      write_pose_text(o->transform_out, {&pose, 1}, {.force = o->write.force});
    }
    if (!o->output.empty()) {
      PointCloud aligned = source;
      transform_in_place(aligned, r.transform);
      write_point_cloud(o->output, aligned, w);
    }
    events.finish(true);  // after the outputs: a failed write leaves no "ok" behind
    return 0;
  };
}

}  // namespace cloudforge::cli
