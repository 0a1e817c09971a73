#pragma once
// Keyframe interpolation as the glTF 2.0 spec defines it (Appendix C): STEP, LINEAR (slerp for
// rotations) and CUBICSPLINE (Hermite with in/out tangents scaled by the key interval; rotations
// normalized after). Times outside the keys clamp to the first or last value.
#include <string>
#include <vector>

namespace skelmo {

enum class Interpolation { linear, step, cubic_spline };

struct Keyframes {
  Interpolation interpolation = Interpolation::linear;
  int width = 3;             // floats per value: 3 (translation, scale) or 4 (rotation xyzw)
  bool rotation = false;     // slerp and normalize
  std::vector<float> times;  // [K] strictly increasing
  // [K * width]; cubic_spline: [K * 3 * width] as (in-tangent, value, out-tangent) per key
  std::vector<float> values;

  int num_keys() const { return static_cast<int>(times.size()); }
  float start() const { return times.empty() ? 0.0f : times.front(); }
  float end() const { return times.empty() ? 0.0f : times.back(); }
};

// Writes the value at time t into out[0 .. width).
void sample_keyframes(const Keyframes& keys, float t, float* out);

// Spherical linear interpolation of unit quaternions (xyzw) along the shorter arc, glTF's formula.
void slerp(const float* a, const float* b, float t, float* out);

}  // namespace skelmo
