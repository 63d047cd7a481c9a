#pragma once
// The one timing rule of every benchmark program, ours and the peers' (C++17, header only):
// the median wall time of `runs` calls. A first call shorter than a second only warms up (thread
// pools, allocator, page cache) and is not counted, so every side of a comparison is timed alike.
#include <algorithm>
#include <chrono>
#include <vector>

template <typename F>
double median_seconds(int runs, F&& f) {
  const auto once = [&] {
    const auto start = std::chrono::steady_clock::now();
    f();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  std::vector<double> t;
  const double first = once();
  if (first >= 1.0) t.push_back(first);
  while (static_cast<int>(t.size()) < std::max(runs, 1)) t.push_back(once());
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}
