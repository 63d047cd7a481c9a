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
#include "pipeline/run_folder.hpp"

namespace cloudforge::pipeline {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

using detail::Action;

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

class Executor {
 public:
  Executor(const Pipeline& p, const RunOptions& o)
      : p_(p),
        o_(o),
        n_(p.nodes.size()),
        reports_(n_),
        outputs_(n_),
        actions_(n_, Action::Run),
        consumers_left_(n_, 0),
        started_(n_, false),
        finished_(n_, false),
        last_progress_(n_) {
    if (!o.workdir.empty()) folder_.emplace(p, o);
    for (std::size_t i = 0; i < n_; ++i) {
      reports_[i].tag = p.nodes[i].tag;
      reports_[i].type = p.nodes[i].definition->name;
    }
  }

  RunReport run() {
    start_ = Clock::now();
    emit_started();
    try {
      if (folder_) {
        detail::RunPlan plan = folder_->plan();
        actions_ = std::move(plan.actions);
        outputs_ = std::move(plan.loaded);
      }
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
  std::optional<detail::RunFolder> folder_;
  std::vector<StageReport> reports_;
  std::vector<std::optional<Data>> outputs_;
  std::vector<Action> actions_;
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
    if (folder_) folder_->report_cached(i, outputs_[i], r);
    if (r.preview.empty() && outputs_[i] && folder_ && o_.preview_points > 0)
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
        if (folder_) folder_->keep(i, *out);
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
      if (folder_ && o_.preview_points > 0) {
        // A writer's output is its input: point at the input's preview instead of a copy.
        if (node.definition->kind == StageKind::Writer && !node.inputs.empty()) {
          std::lock_guard lock(mutex_);
          r.preview = reports_[node.inputs[0]].preview;
        }
        if (r.preview.empty()) preview(i, *out);
      }
      if (folder_) folder_->keep_report(i, r);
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

  void preview(std::size_t i, const Data& out) {
    try {
      reports_[i].preview = folder_->write_preview(i, out);
    } catch (const Error& e) {
      emit(events::warning(reports_[i].tag, std::string("no preview: ") + e.what()));
    }
  }

  // After any run, finished or not: the folder keeps this pipeline's results and, within the
  // budget, the most recently used of earlier runs.
  void keep_within_budget(CacheReport& cache) {
    try {
      folder_->keep_within_budget(cache);
    } catch (const std::exception& e) {
      emit(events::warning(std::string("the run folder's cache was not trimmed: ") + e.what()));
    }
  }

  RunReport finish(const std::string& error) {
    RunReport report;
    report.stages = reports_;
    report.error = error;
    report.cancelled = error.empty() && stop_;
    report.ok = error.empty() && !stop_;
    report.wall_seconds = since_start();
    for (const StageReport& s : reports_) {
      report.cache.reused += s.status == StageStatus::Cached;
      report.cache.ran += s.status == StageStatus::Done || s.status == StageStatus::Failed;
    }
    if (folder_) keep_within_budget(report.cache);
    emit(events::pipeline_finished(report.ok          ? events::run_status::kOk
                                   : report.cancelled ? events::run_status::kCancelled
                                                      : events::run_status::kFailed,
                                   report.wall_seconds, error));
    return report;
  }
};

}  // namespace

RunReport run_pipeline(const Pipeline& pipeline, const RunOptions& options) {
  Executor executor(pipeline, options);
  return executor.run();
}

}  // namespace cloudforge::pipeline
