#include "cloudforge/core/parallel.hpp"

#include <memory>
#include <mutex>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

namespace cloudforge {
namespace {

std::mutex g_limit_mutex;
std::unique_ptr<tbb::global_control> g_limit;
std::size_t g_threads = 0;

}  // namespace

void set_thread_limit(std::size_t threads) {
  std::lock_guard lock(g_limit_mutex);
  g_limit.reset();
  g_threads = threads;
  if (threads > 0) {
    g_limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    threads);
  }
}

std::size_t thread_limit() {
  std::lock_guard lock(g_limit_mutex);
  if (g_threads > 0) return g_threads;
  return static_cast<std::size_t>(tbb::info::default_concurrency());
}

void parallel_for(std::size_t n, std::size_t grain,
                  const std::function<void(std::size_t, std::size_t)>& body) {
  if (n == 0) return;
  if (grain == 0) grain = 1;
  if (n <= grain) {
    body(0, n);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                    [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
}

void parallel_invoke(const std::function<void()>& a, const std::function<void()>& b) {
  tbb::parallel_invoke(a, b);
}

}  // namespace cloudforge
