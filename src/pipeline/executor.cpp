// The pipeline executor: a ready-queue scheduler over the DAG, one thread per running stage.
#include "cloudforge/pipeline/executor.hpp"

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <new>
#include <optional>
#include <stdexcept>
#include <thread>

#include <sys/resource.h>

#include "cloudforge/pipeline/events.hpp"
#include "cloudforge/stats/cloud_summary.hpp"
#include "pipeline/run_store.hpp"

namespace cloudforge::pipeline {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

// What the executor does with a stage.
enum class Action { Run, LoadSaved, PassThrough, Skip };

double cpu_seconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

double peak_rss_mb() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

json bbox_json(const CloudSummary& s) {
  return {{"min", {s.min.x(), s.min.y(), s.min.z()}}, {"max", {s.max.x(), s.max.y(), s.max.z()}}};
}

class Executor {
 public:
  Executor(const Pipeline& p, const RunOptions& o)
      : p_(p),
        o_(o),
        n_(p.nodes.size()),
        reports_(n_),
        outputs_(n_),
        actions_(n_, Action::Run),
        hashes_(n_, 0),
        consumers_left_(n_, 0),
        started_(n_, false),
        finished_(n_, false),
        last_progress_(n_) {
    if (!o.workdir.empty()) store_.emplace(o.workdir);
    for (std::size_t i = 0; i < n_; ++i) {
      reports_[i].tag = p.nodes[i].tag;
      reports_[i].type = p.nodes[i].definition->name;
    }
  }

  RunReport run() {
    start_ = Clock::now();
    emit_started();
    try {
      if (store_) plan_resume();
    } catch (const Error& e) {
      return finish(std::string("cannot prepare the run: ") + e.what());
    }
    schedule();
    return finish(first_error_);
  }

 private:
  const Pipeline& p_;
  const RunOptions& o_;
  const std::size_t n_;
  std::optional<detail::RunStore> store_;
  std::vector<StageReport> reports_;
  std::vector<std::optional<Data>> outputs_;
  std::vector<Action> actions_;
  std::vector<std::uint64_t> hashes_;
  std::vector<std::size_t> consumers_left_;
  std::vector<bool> started_, finished_;
  std::vector<Clock::time_point> last_progress_;
  std::mutex mutex_, event_mutex_;
  std::condition_variable wake_;
  std::atomic<bool> stop_{false};
  std::string first_error_;
  std::size_t running_ = 0;
  Clock::time_point start_;

  double since_start() const {
    return std::chrono::duration<double>(Clock::now() - start_).count();
  }

  // A mesh stage that keeps the UVs (a transform, smoothing, cleaning) keeps their texture;
  // one that does not (simplification) says the texture is gone.
  static void carry_texture(const std::vector<Data>& inputs, Data& out, StageContext& ctx) {
    if (inputs.empty() || !inputs[0].texture || !out.mesh || out.texture) return;
    const TriangleMesh& m = *out.mesh;
    if (!m.triangles.empty() && m.triangle_uvs.size() == 3 * m.triangles.size()) {
      out.texture = inputs[0].texture;
    } else if (ctx.warn) {
      ctx.warn(
          "the input's texture is dropped: this stage does not keep the mesh's UVs "
          "(texture the mesh after it, e.g. with rgbd.texture)");
    }
  }

  void emit(json event) {
    std::lock_guard lock(event_mutex_);
    // Under the lock: stages on two threads keep times in order.
    event[events::field::kTime] = since_start();
    for (const EventSink& sink : o_.sinks) sink(event);
  }

  void emit_started() {
    json stages = json::array();
    for (const StageNode& node : p_.nodes) {
      json inputs = json::array();
      for (std::size_t j : node.inputs) inputs.push_back(p_.nodes[j].tag);
      stages.push_back(
          events::stage_entry(node.tag, node.definition->name, inputs, node.params.json()));
    }
    emit(events::pipeline_started(p_.source, o_.workdir.string(), stages));
    for (const Problem& w : p_.warnings) emit(events::warning(w.text()));
  }

  // Hashes every stage and decides, from the sinks back, which stages must run, which outputs
  // can be loaded from the run directory and which need nothing at all.
  void plan_resume() {
    for (std::size_t i : p_.order) {
      std::vector<std::uint64_t> in;
      for (std::size_t j : p_.nodes[i].inputs) in.push_back(hashes_[j]);
      hashes_[i] = detail::hash_stage(p_.nodes[i], in);
    }
    std::vector<bool> demanded(n_, false), has_consumer(n_, false);
    for (const StageNode& node : p_.nodes) {
      for (std::size_t j : node.inputs) has_consumer[j] = true;
    }
    for (auto it = p_.order.rbegin(); it != p_.order.rend(); ++it) {
      const std::size_t i = *it;
      const StageNode& node = p_.nodes[i];
      if (!has_consumer[i]) demanded[i] = true;
      if (!demanded[i]) {
        actions_[i] = Action::Skip;
        continue;
      }
      const bool writer = node.definition->kind == StageKind::Writer;
      bool needs_inputs = true;
      if (o_.resume && writer && store_->writer_done(node, i, hashes_[i])) {
        actions_[i] = has_consumer[i] ? Action::PassThrough : Action::Skip;
        needs_inputs = has_consumer[i];
      } else if (o_.resume && !writer && !reads_a_file(node) && has_consumer[i] && saved(i)) {
        actions_[i] = Action::LoadSaved;
        needs_inputs = false;
      }
      if (needs_inputs) {
        for (std::size_t j : node.inputs) demanded[j] = true;
      }
    }
  }

  // A file reader is re-run on resume rather than saved: its input is already on disk.
  static bool reads_a_file(const StageNode& node) {
    return node.definition->kind == StageKind::Reader && node.params.has("filename");
  }

  bool saved(std::size_t i) {
    // A saved output that cannot be read (e.g. cut short by a crash) is simply recomputed.
    try {
      if (auto d = store_->load(p_.nodes[i], i, hashes_[i])) {
        outputs_[i] = std::move(d);
        return true;
      }
    } catch (const Error&) {
    }
    return false;
  }

  bool inputs_ready(std::size_t i) const {
    for (std::size_t j : p_.nodes[i].inputs) {
      if (!finished_[j] || !outputs_[j]) return false;
    }
    return true;
  }

  void schedule() {
    for (std::size_t i = 0; i < n_; ++i) {
      for (std::size_t j : p_.nodes[i].inputs) {
        if (actions_[i] == Action::Run || actions_[i] == Action::PassThrough) ++consumers_left_[j];
      }
    }
    std::vector<std::thread> threads;
    std::unique_lock lock(mutex_);
    for (;;) {
      if (o_.cancel && o_.cancel->load()) stop_ = true;
      bool launched = false;
      for (std::size_t i : p_.order) {
        if (started_[i] || stop_ || running_ >= std::max<std::size_t>(1, o_.jobs)) continue;
        if (actions_[i] == Action::Skip || actions_[i] == Action::LoadSaved) {
          started_[i] = finished_[i] = true;
          complete_without_running(i);
          launched = true;
          continue;
        }
        if (!inputs_ready(i)) continue;
        started_[i] = true;
        ++running_;
        launched = true;
        threads.emplace_back([this, i] { execute(i); });
      }
      if (launched) continue;
      if (running_ == 0) break;
      wake_.wait_for(lock, std::chrono::milliseconds(50));
    }
    lock.unlock();
    for (std::thread& t : threads) t.join();
    for (std::size_t i = 0; i < n_; ++i) {
      if (reports_[i].status == StageStatus::Pending) {
        reports_[i].status =
            stop_ && first_error_.empty() ? StageStatus::Cancelled : StageStatus::NotRun;
      }
    }
  }

  // A cached stage reports what its run reported: the summary and preview kept in the run folder.
  void complete_without_running(std::size_t i) {
    StageReport& r = reports_[i];
    r.status = StageStatus::Cached;
    const auto saved = store_ ? store_->load_report(p_.nodes[i], i, hashes_[i]) : std::nullopt;
    if (outputs_[i])
      r.summary = summarize_data(*outputs_[i]);
    else if (saved)
      r.summary = saved->value("summary", json());
    if (saved && saved->contains("preview") && (*saved)["preview"].is_string()) {
      const std::string path = (*saved)["preview"];
      std::error_code ec;
      if (!path.empty() && std::filesystem::exists(path, ec)) r.preview = path;
    }
    if (r.preview.empty() && outputs_[i] && store_ && o_.preview_points > 0)
      preview(i, *outputs_[i]);
    emit(events::stage_finished({.stage = r.tag,
                                 .type = r.type,
                                 .status = stage_status_name(r.status),
                                 .peak_rss_mb = peak_rss_mb(),
                                 .summary = r.summary,
                                 .preview = r.preview}));
  }

  StageContext context(std::size_t i) {
    StageContext ctx;
    ctx.progress.cancel = &stop_;
    const std::string tag = p_.nodes[i].tag;
    ctx.progress.report = [this, i, tag](double fraction, std::string_view message) {
      const auto now = Clock::now();
      if (now - last_progress_[i] < std::chrono::milliseconds(100) && fraction < 1.0) return;
      last_progress_[i] = now;
      emit(events::progress(tag, fraction, message));
    };
    ctx.warn = [this, tag](const std::string& message) { emit(events::warning(tag, message)); };
    return ctx;
  }

  void execute(std::size_t i) {
    const StageNode& node = p_.nodes[i];
    StageReport& r = reports_[i];
    std::vector<Data> inputs;
    {
      std::lock_guard lock(mutex_);
      for (std::size_t j : node.inputs) inputs.push_back(*outputs_[j]);
      r.status = StageStatus::Running;
    }
    emit(events::stage_started(r.tag, r.type));
    const auto wall0 = Clock::now();
    const double cpu0 = cpu_seconds();
    std::optional<Data> out;
    std::string error;
    bool cancelled = false;
    try {
      if (actions_[i] == Action::PassThrough) {
        out = inputs.at(0);
      } else {
        StageContext ctx = context(i);
        out = node.definition->run(inputs, node.params, ctx);
        carry_texture(inputs, *out, ctx);
        if (store_) persist(i, *out);
      }
    } catch (const Cancelled&) {
      cancelled = true;
    } catch (const std::bad_alloc&) {
      error = "out of memory";  // std::bad_alloc's own text means nothing to a user
    } catch (const std::length_error&) {
      error = "out of memory (an array larger than this machine can hold was asked for)";
    } catch (const std::exception& e) {
      error = e.what();
    }
    r.wall_seconds = std::chrono::duration<double>(Clock::now() - wall0).count();
    r.cpu_seconds = cpu_seconds() - cpu0;
    r.peak_rss_mb = peak_rss_mb();
    if (out) {
      r.summary = summarize_data(*out);
      if (store_ && o_.preview_points > 0) {
        // A writer's output is its input: point at the input's preview instead of a copy.
        if (node.definition->kind == StageKind::Writer && !node.inputs.empty()) {
          std::lock_guard lock(mutex_);
          r.preview = reports_[node.inputs[0]].preview;
        }
        if (r.preview.empty()) preview(i, *out);
      }
      if (store_) save_report(i);
    }
    std::lock_guard lock(mutex_);
    if (out) {
      r.status = actions_[i] == Action::PassThrough ? StageStatus::Cached : StageStatus::Done;
      outputs_[i] = std::move(out);
      emit(events::stage_finished({.stage = r.tag,
                                   .type = r.type,
                                   .status = stage_status_name(r.status),
                                   .wall_s = r.wall_seconds,
                                   .cpu_s = r.cpu_seconds,
                                   .peak_rss_mb = r.peak_rss_mb,
                                   .summary = r.summary,
                                   .preview = r.preview}));
    } else if (cancelled) {
      r.status = StageStatus::Cancelled;
      emit(events::stage_cancelled(r.tag));
    } else {
      r.status = StageStatus::Failed;
      r.error = error;
      if (first_error_.empty()) first_error_ = r.tag + ": " + error;
      stop_ = true;
      emit(events::error(r.tag, error));
    }
    finished_[i] = true;
    // Free inputs nobody else still needs, so long pipelines keep memory bounded.
    for (std::size_t j : node.inputs) {
      if (--consumers_left_[j] == 0) outputs_[j].reset();
    }
    --running_;
    wake_.notify_all();
  }

  void persist(std::size_t i, const Data& out) {
    const StageNode& node = p_.nodes[i];
    if (hashes_[i] == 0) {
      std::vector<std::uint64_t> in;
      for (std::size_t j : node.inputs) in.push_back(hashes_[j]);
      hashes_[i] = detail::hash_stage(node, in);
    }
    if (node.definition->kind == StageKind::Writer) {
      store_->mark_writer_done(node, i, hashes_[i]);
    } else if (!reads_a_file(node)) {
      store_->save(node, i, hashes_[i], out);
    }
  }

  void save_report(std::size_t i) {
    try {
      store_->save_report(p_.nodes[i], i, hashes_[i],
                          {{"summary", reports_[i].summary}, {"preview", reports_[i].preview}});
    } catch (const std::exception&) {
      // Only a resumed run's report of this stage would be poorer.
    }
  }

  void preview(std::size_t i, const Data& out) {
    try {
      reports_[i].preview = store_->write_preview(p_.nodes[i], i, out, o_.preview_points);
    } catch (const Error& e) {
      emit(events::warning(reports_[i].tag, std::string("no preview: ") + e.what()));
    }
  }

  RunReport finish(const std::string& error) {
    RunReport report;
    report.stages = reports_;
    report.error = error;
    report.cancelled = error.empty() && stop_;
    report.ok = error.empty() && !stop_;
    report.wall_seconds = since_start();
    if (report.ok && store_ && !o_.keep_intermediate) store_->drop_outputs();
    emit(events::pipeline_finished(report.ok          ? events::run_status::kOk
                                   : report.cancelled ? events::run_status::kCancelled
                                                      : events::run_status::kFailed,
                                   report.wall_seconds, error));
    return report;
  }
};

}  // namespace

const char* stage_status_name(StageStatus s) {
  switch (s) {
    case StageStatus::Pending:
      return "pending";
    case StageStatus::Running:
      return "running";
    case StageStatus::Done:
      return "done";
    case StageStatus::Cached:
      return "cached";
    case StageStatus::Failed:
      return "failed";
    case StageStatus::Cancelled:
      return "cancelled";
    case StageStatus::NotRun:
      return "not_run";
  }
  return "?";
}

json summarize_data(const Data& data) {
  if (data.mesh) {
    const CloudSummary s =
        summarize(std::span<const Eigen::Vector3f>(data.mesh->vertices), {.spacing_samples = 0});
    json j = {{"type", "mesh"},
              {"vertices", data.mesh->vertices.size()},
              {"triangles", data.mesh->triangles.size()}};
    if (s.finite > 0) j["bbox"] = bbox_json(s);
    return j;
  }
  const PointCloud& c = *data.cloud;
  const CloudSummary s = summarize(c, {.spacing_samples = 0});
  json attributes = json::array();
  if (c.has_normals()) attributes.push_back("normals");
  if (c.has_colors()) attributes.push_back("colors");
  if (c.has_intensity()) attributes.push_back("intensity");
  for (const auto& e : c.extra) attributes.push_back(e.name);
  json j = {{"type", "point_cloud"},
            {"points", s.points},
            {"finite", s.finite},
            {"attributes", attributes}};
  if (c.is_organized()) j["organized"] = {c.width, c.height};
  if (s.finite > 0) j["bbox"] = bbox_json(s);
  return j;
}

RunReport run_pipeline(const Pipeline& pipeline, const RunOptions& options) {
  Executor executor(pipeline, options);
  return executor.run();
}

}  // namespace cloudforge::pipeline
