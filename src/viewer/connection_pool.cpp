// Workers are started on demand and end after a quiet spell; a finished worker is joined by the
// next enqueue or by shutdown, never by itself.
#include "connection_pool.hpp"

namespace cloudforge::viewer::detail {

ConnectionPool::ConnectionPool(std::size_t max_workers, std::chrono::milliseconds idle_exit)
    : max_workers_(max_workers == 0 ? 1 : max_workers), idle_exit_(idle_exit) {}

ConnectionPool::~ConnectionPool() {
  shutdown();
}

void ConnectionPool::enqueue(std::function<void()> job) {
  std::lock_guard lock(mutex_);
  join_finished();
  jobs_.push_back(std::move(job));
  const std::size_t live = workers_.size();
  if (idle_ >= jobs_.size() || live >= max_workers_) {
    wake_.notify_one();
    return;
  }
  workers_.emplace_back();
  auto self = std::prev(workers_.end());
  self->thread = std::thread([this, self] { work(self); });
}

void ConnectionPool::work(std::list<Worker>::iterator self) {
  std::unique_lock lock(mutex_);
  for (;;) {
    ++idle_;
    const bool woken =
        wake_.wait_for(lock, idle_exit_, [this] { return shutting_down_ || !jobs_.empty(); });
    --idle_;
    if (jobs_.empty()) {
      // Quiet for idle_exit_, or shutting down with nothing left to run.
      if (!woken || shutting_down_) break;
      continue;
    }
    std::function<void()> job = std::move(jobs_.front());
    jobs_.pop_front();
    lock.unlock();
    job();
    lock.lock();
  }
  self->finished = true;
}

void ConnectionPool::join_finished() {
  for (auto it = workers_.begin(); it != workers_.end();) {
    if (!it->finished) {
      ++it;
      continue;
    }
    it->thread.join();
    it = workers_.erase(it);
  }
}

void ConnectionPool::shutdown() {
  std::list<Worker> all;
  {
    std::lock_guard lock(mutex_);
    shutting_down_ = true;
    wake_.notify_all();
    all.splice(all.end(), workers_);
  }
  for (Worker& w : all) {
    if (w.thread.joinable()) w.thread.join();
  }
}

std::size_t ConnectionPool::worker_count() const {
  std::lock_guard lock(mutex_);
  return workers_.size();
}

}  // namespace cloudforge::viewer::detail
