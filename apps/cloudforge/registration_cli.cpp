#include "registration_cli.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "cli_context.hpp"
#include "cloudforge/pipeline/events.hpp"

namespace cloudforge::cli {

struct EventFile::State {
  std::ofstream out;
  std::string stage;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  void emit(nlohmann::json e) {
    e[pipeline::events::field::kTime] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out << e.dump() << '\n' << std::flush;  // a live reader sees every line as it happens
  }
};

EventFile::EventFile(const std::string& path, std::string stage) {
  if (path.empty()) return;
  state_ = std::make_shared<State>();
  state_->stage = std::move(stage);
  state_->out.open(path, std::ios::trunc);
  if (!state_->out) throw IoError(path, "cannot write the events file");
}

Progress EventFile::progress(Progress inner) {
  if (!state_) return inner;
  Progress p = inner;
  p.report = [state = state_, inner](double fraction, std::string_view message) {
    if (inner.report) inner.report(fraction, message);
    state->emit(pipeline::events::progress(state->stage, fraction, message));
  };
  return p;
}

void EventFile::finish(bool ok) {
  if (!state_) return;
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - state_->start).count();
  state_->emit(pipeline::events::pipeline_finished(
      ok ? pipeline::events::run_status::kOk : pipeline::events::run_status::kFailed, wall,
      ok ? "" : "the result failed the trust checks"));
}

void check_outputs(const std::vector<std::string>& inputs,
                   const std::vector<std::pair<std::string, std::string>>& outputs) {
  namespace fs = std::filesystem;
  const auto same = [](const std::string& a, const std::string& b) {
    std::error_code ec;
    return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
  };
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& [flag, path] = outputs[i];
    if (path.empty()) continue;
    for (const std::string& in : inputs) {
      if (same(path, in)) throw UsageError(flag + " " + path + ": would replace the input " + in);
    }
    for (std::size_t k = 0; k < i; ++k) {
      if (!outputs[k].second.empty() && same(path, outputs[k].second)) {
        throw UsageError(flag + " " + path + ": is also " + outputs[k].first);
      }
    }
    const fs::path folder = fs::path(path).parent_path();
    if (!folder.empty() && !fs::is_directory(folder)) {
      throw UsageError(flag + " " + path + ": the folder " + folder.string() + " does not exist");
    }
  }
}

void require_points(const PointCloud& cloud, const std::string& path) {
  std::size_t finite = 0;
  for (const auto& p : cloud.points) finite += is_finite(p);
  if (finite < 3) {
    throw IoError(
        path, "has " + std::to_string(finite) + " finite points; registration needs at least 3");
  }
}

nlohmann::json finite_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nullptr;
}

void print_pair_report(const PairRegistration& r, const std::string& source,
                       const std::string& target, bool json) {
  const Eigen::Matrix4d m = r.transform.matrix();
  if (json) {
    nlohmann::json j{{"source", source},
                     {"target", target},
                     {"trusted", r.trust.trusted},
                     {"reasons", r.trust.reasons},
                     {"global", r.global_used},
                     {"fitness", r.fine.fitness},
                     {"inlier_rmse", r.fine.inlier_rmse},
                     {"plane_rmse", finite_or_null(r.fine.plane_rmse)},
                     {"surface_fitness", finite_or_null(r.fine.surface_fitness)},
                     {"iterations", r.fine.iterations},
                     {"converged", r.fine.converged},
                     {"voxel_size", r.voxel_size},
                     {"normals_estimated", r.normals_estimated},
                     {"starts_searched", r.starts_searched},
                     {"search_replaced", r.search_replaced}};
    for (int i = 0; i < 4; ++i) {
      for (int k = 0; k < 4; ++k) j["transform"].push_back(m(i, k));
    }
    for (int i = 0; i < 6; ++i) {
      for (int k = 0; k < 6; ++k) j["information"].push_back(r.fine.information(i, k));
    }
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("register: %s -> %s: %s\n", source.c_str(), target.c_str(),
              r.trust.trusted ? "trusted" : "NOT trusted");
  std::printf("  %s%zu-level ICP, finest voxel %.4g m\n",
              r.global_used ? "global (FPFH + RANSAC), then " : "", r.levels.size(), r.voxel_size);
  std::printf("  fitness %.4f  inlier RMSE %.4g m  iterations %zu  converged %s\n", r.fine.fitness,
              r.fine.inlier_rmse, r.fine.iterations, r.fine.converged ? "yes" : "no");
  if (std::isfinite(r.fine.plane_rmse)) {
    std::printf("  surface fitness %.4f  plane RMSE %.4g m\n", r.fine.surface_fitness,
                r.fine.plane_rmse);
  }
  if (r.starts_searched > 0) {
    std::printf("  rotation search: %zu starts; %s\n", r.starts_searched,
                r.search_replaced ? "the result is from the search" : "none was trusted");
  }
  for (const std::string& why : r.trust.reasons) std::printf("  - %s\n", why.c_str());
  std::printf("transform (source -> target):\n");
  for (int i = 0; i < 4; ++i) {
    std::printf("  %.17g %.17g %.17g %.17g\n", m(i, 0), m(i, 1), m(i, 2), m(i, 3));
  }
}

Error untrusted_error(const Trust& trust) {
  std::string why;
  for (const std::string& r : trust.reasons) why += (why.empty() ? "" : "; ") + r;
  return Error("the registration cannot be trusted: " + why + " (--accept-weak keeps it anyway)");
}

}  // namespace cloudforge::cli
