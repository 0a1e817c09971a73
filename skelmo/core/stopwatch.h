#pragma once
// Wall time for stage timings (benchmarks, the sampler's and the evaluator's seconds, the
// trainer's steps/s): a steady clock and the seconds since a point of it.
#include <chrono>

namespace skelmo {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace skelmo
