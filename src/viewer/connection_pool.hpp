#pragma once
// The server's connection workers: httplib gives every connection a worker for its whole life
// (an event stream, an idle keep-alive, a client that sends half a request), so a fixed pool of
// 32 was exhausted by 32 streams. This pool starts a worker when none is idle, up to a cap far
// above what a browser opens, and lets idle workers end.
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <list>
#include <mutex>
#include <thread>

#include <httplib.h>

namespace cloudforge::viewer::detail {

class ConnectionPool final : public httplib::TaskQueue {
 public:
  // Past `max_workers` busy connections, new ones wait in order for a worker.
  explicit ConnectionPool(std::size_t max_workers,
                          std::chrono::milliseconds idle_exit = std::chrono::seconds(10));
  ~ConnectionPool() override;
  ConnectionPool(const ConnectionPool&) = delete;
  ConnectionPool& operator=(const ConnectionPool&) = delete;

  void enqueue(std::function<void()> job) override;
  void shutdown() override;  // runs what is queued, then joins every worker

  std::size_t worker_count() const;

 private:
  struct Worker {
    std::thread thread;
    bool finished = false;
  };
  void work(std::list<Worker>::iterator self);
  void join_finished();  // with mutex_ held; joins workers that ended (they only exit, so fast)

  const std::size_t max_workers_;
  const std::chrono::milliseconds idle_exit_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> jobs_;
  std::list<Worker> workers_;
  std::size_t idle_ = 0;
  bool shutting_down_ = false;
};

}  // namespace cloudforge::viewer::detail
