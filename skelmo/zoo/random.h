#pragma once
// The zoo's random numbers: std::mt19937_64 (whose output sequence the standard fixes) turned into
// numbers by plain arithmetic, not by std::*_distribution (whose algorithms differ between
// standard libraries), so a seed gives the same character and motion everywhere.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace skelmo::zoo {

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  // Uniform in [0, 1) with 24 random bits.
  float uniform() { return float(engine_() >> 40) * (1.0f / 16777216.0f); }
  float range(float lo, float hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [lo, hi] (inclusive).
  int integer(int lo, int hi) { return lo + int((engine_() >> 16) % uint64_t(hi - lo + 1)); }
  bool chance(float p) { return uniform() < p; }
  template <typename T>
  const T& pick(const std::vector<T>& v) {
    return v[integer(0, int(v.size()) - 1)];
  }

 private:
  std::mt19937_64 engine_;
};

// A seed for an independent stream: `seed` mixed with `salt` (splitmix64 finalizer).
inline uint64_t mix_seed(uint64_t seed, uint64_t salt) {
  uint64_t z = seed + 0x9E3779B97F4A7C15ull * (salt + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// FNV-1a: a seed from a name that is the same on every machine (std::hash is not promised to be).
inline uint64_t name_seed(const std::string& name) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : name) h = (h ^ c) * 1099511628211ull;
  return h;
}

}  // namespace skelmo::zoo
