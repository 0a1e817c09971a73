#include "skelmo/asset/animation_sampling.h"

#include <algorithm>
#include <cmath>

namespace skelmo {

void slerp(const float* a, const float* b, float t, float* out) {
  float d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  const float sign = d < 0 ? -1.0f : 1.0f;  // the shorter arc: q and -q are the same rotation
  d = std::min(1.0f, std::fabs(d));
  const float angle = std::acos(d);
  float wa = 1 - t, wb = t;
  if (angle > 1e-5f) {
    wa = std::sin(angle * (1 - t)) / std::sin(angle);
    wb = std::sin(angle * t) / std::sin(angle);
  }
  float norm = 0;
  for (int i = 0; i < 4; ++i) {
    out[i] = wa * a[i] + sign * wb * b[i];
    norm += out[i] * out[i];
  }
  norm = std::sqrt(norm);
  if (norm > 0)
    for (int i = 0; i < 4; ++i) out[i] /= norm;
}

void sample_keyframes(const Keyframes& keys, float t, float* out) {
  const int w = keys.width;
  const int K = keys.num_keys();
  const bool cubic = keys.interpolation == Interpolation::cubic_spline;
  // Value of key k (for cubic splines, the middle element of its triple).
  auto value = [&](int k) { return &keys.values[size_t(cubic ? 3 * k + 1 : k) * w]; };
  auto normalize = [&] {
    if (!keys.rotation) return;
    float n = 0;
    for (int i = 0; i < w; ++i) n += out[i] * out[i];
    n = std::sqrt(n);
    if (n > 0)
      for (int i = 0; i < w; ++i) out[i] /= n;
  };
  if (K == 0) return;
  if (K == 1 || t <= keys.times.front() || t >= keys.times.back()) {
    const int k = (K == 1 || t <= keys.times.front()) ? 0 : K - 1;
    std::copy(value(k), value(k) + w, out);
    normalize();
    return;
  }
  // Key interval [k, k+1] holding t.
  const int k =
      int(std::upper_bound(keys.times.begin(), keys.times.end(), t) - keys.times.begin()) - 1;
  const float t0 = keys.times[k], t1 = keys.times[k + 1], td = t1 - t0;
  const float s = (t - t0) / td;
  switch (keys.interpolation) {
    case Interpolation::step:
      std::copy(value(k), value(k) + w, out);
      break;
    case Interpolation::linear:
      if (keys.rotation) {
        slerp(value(k), value(k + 1), s, out);
      } else {
        for (int i = 0; i < w; ++i) out[i] = (1 - s) * value(k)[i] + s * value(k + 1)[i];
      }
      break;
    case Interpolation::cubic_spline: {
      const float* v0 = value(k);
      const float* b0 = &keys.values[size_t(3 * k + 2) * w];  // out-tangent of key k
      const float* v1 = value(k + 1);
      const float* a1 = &keys.values[size_t(3 * (k + 1)) * w];  // in-tangent of key k+1
      const float s2 = s * s, s3 = s2 * s;
      for (int i = 0; i < w; ++i)
        out[i] = (2 * s3 - 3 * s2 + 1) * v0[i] + td * (s3 - 2 * s2 + s) * b0[i] +
                 (-2 * s3 + 3 * s2) * v1[i] + td * (s3 - s2) * a1[i];
      normalize();
      break;
    }
  }
}

}  // namespace skelmo
