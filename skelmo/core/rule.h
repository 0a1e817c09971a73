#pragma once
// A numeric rule on one config field: an interval, open or closed at each end, or no rule.
#include <cmath>
#include <limits>
#include <string>

namespace skelmo {

struct Rule {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  bool any() const { return std::isinf(lo) && std::isinf(hi); }
  bool holds(double x) const {
    return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
  // "must be > 0", "must be in [0, 1)", "must be >= 1".
  std::string text() const;
};

inline Rule at_least(double lo) {
  return {lo, std::numeric_limits<double>::infinity(), false, false};
}
inline Rule in_range(double lo, double hi) {
  return {lo, hi, false, false};
}
inline Rule in_open_closed(double lo, double hi) {
  return {lo, hi, true, false};
}
inline Rule in_closed_open(double lo, double hi) {
  return {lo, hi, false, true};
}

}  // namespace skelmo
