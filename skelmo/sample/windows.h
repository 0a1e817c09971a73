#pragma once
// Videos longer than the model's window L (data.frames) are generated in overlapping windows and
// blended into one motion. torch-free.
#include <cstdint>
#include <vector>

#include "skelmo/asset/skeleton.h"

namespace skelmo::sample {

struct Window {
  int start = 0, frames = 0;  // frames [start, start + frames) of the video
};

// Frames consecutive windows of `window` frames share: sample.window_overlap * window, rounded,
// in [0, window - 1].
int overlap_frames(int window, double overlap_share);

// The windows that cover `frames` frames. frames <= window: one window of all of them (the model
// pads it to L with the frame mask). Longer: n = ceil((frames - window) / (window - overlap)) + 1
// windows of exactly `window` frames, their starts spread evenly from 0 to frames - window, so
// consecutive windows share at least `overlap` frames. Deterministic.
std::vector<Window> plan_windows(int frames, int window, int overlap);

// One motion [frames, J, 3] from each window's [window.frames, J, 3], built left to right: where a
// window overlaps what is already built (O frames), a linear cross-fade hands over from the old
// to the new, the new window's weight rising (k + 1) / (O + 1) over the overlap; past it, the
// window is copied. Blending global joint positions (the model's output) before IK keeps every
// seam continuous; IK then restores bone lengths on the whole sequence.
JointPositions blend_windows(const std::vector<Window>& windows,
                             const std::vector<JointPositions>& parts, int frames);

}  // namespace skelmo::sample
