// Wall-clock timing of CPU work for the benchmarks: the median of several runs after a warm-up.
#pragma once

#include <algorithm>
#include <chrono>
#include <functional>
#include <vector>

namespace rtwave::bench {

struct Stat {
  double median = 0, min = 0, max = 0;  // seconds
};

// Seconds one call of f takes.
inline double timeOnce(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

inline Stat measureCpu(int runs, const std::function<void()>& f) {
  f();  // warm-up
  std::vector<double> s;
  for (int i = 0; i < runs; ++i) s.push_back(timeOnce(f));
  std::sort(s.begin(), s.end());
  return {s[s.size() / 2], s.front(), s.back()};
}

}  // namespace rtwave::bench
