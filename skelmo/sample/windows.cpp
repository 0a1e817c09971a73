#include "skelmo/sample/windows.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "skelmo/core/error.h"

namespace skelmo::sample {

int overlap_frames(int window, double overlap_share) {
  return std::clamp(int(std::lround(overlap_share * window)), 0, std::max(0, window - 1));
}

std::vector<Window> plan_windows(int frames, int window, int overlap) {
  if (frames < 1 || window < 1 || overlap < 0 || overlap >= window)
    throw Error("plan_windows: " + std::to_string(frames) + " frames, window " +
                std::to_string(window) + ", overlap " + std::to_string(overlap) +
                ": need frames, window >= 1 and 0 <= overlap < window");
  if (frames <= window) return {{0, frames}};
  const int stride = window - overlap, span = frames - window;
  const int n = (span + stride - 1) / stride + 1;
  std::vector<Window> out;
  for (int k = 0; k < n; ++k)
    out.push_back({int((int64_t(k) * span + (n - 1) / 2) / (n - 1)), window});
  return out;
}

JointPositions blend_windows(const std::vector<Window>& windows,
                             const std::vector<JointPositions>& parts, int frames) {
  if (windows.empty() || windows.size() != parts.size())
    throw Error("blend_windows: " + std::to_string(parts.size()) + " parts for " +
                std::to_string(windows.size()) + " windows");
  const int J = parts[0].joints;
  JointPositions out;
  out.frames = frames;
  out.joints = J;
  out.xyz.assign(size_t(frames) * J * 3, 0.0f);
  const size_t row = size_t(J) * 3;
  int built = 0;  // frames [0, built) are done
  for (size_t w = 0; w < windows.size(); ++w) {
    const Window& win = windows[w];
    const JointPositions& part = parts[w];
    if (part.joints != J || part.frames != win.frames || win.start < 0 ||
        win.start + win.frames > frames || win.start > built)
      throw Error("blend_windows: window " + std::to_string(w) + " (start " +
                  std::to_string(win.start) + ", " + std::to_string(win.frames) +
                  " frames) does not continue the motion built so far (" + std::to_string(built) +
                  " frames) or its part has " + std::to_string(part.frames) + " frames of " +
                  std::to_string(part.joints) + " joints");
    const int overlap = std::min(built, win.start + win.frames) - win.start;
    for (int k = 0; k < win.frames; ++k) {
      float* dst = out.xyz.data() + size_t(win.start + k) * row;
      const float* src = part.xyz.data() + size_t(k) * row;
      const float a = k < overlap ? float(k + 1) / float(overlap + 1) : 1.0f;
      for (size_t i = 0; i < row; ++i) dst[i] = (1.0f - a) * dst[i] + a * src[i];
    }
    built = std::max(built, win.start + win.frames);
  }
  if (built != frames)
    throw Error("blend_windows: the windows cover " + std::to_string(built) + " of " +
                std::to_string(frames) + " frames");
  return out;
}

}  // namespace skelmo::sample
