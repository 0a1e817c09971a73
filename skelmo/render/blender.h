#pragma once
// Blender (Debian `blender`, headless under xvfb-run) as a second renderer: Workbench, textured,
// Blender's own studio light, through scripts/blender_render.py of the source tree this binary
// was built from. `skelmo bench render` times it; `skelmo eval --renderer blender` renders the
// benchmark's videos with it (issue 31: a renderer the model never saw in training).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "skelmo/asset/normalize.h"
#include "skelmo/render/camera.h"

namespace skelmo::render {

// A camera at `eye` (glTF space, +Y up) looking at the origin.
struct BlenderCamera {
  Eigen::Vector3f eye{0.0f, 0.0f, 2.0f};  // the protocol's front camera
  float fov_y_degrees = 50.0f;
  // The same camera as SkelMo's (the image's up as close to +Y as the view allows).
  Camera camera(int size) const;
};

struct BlenderRender {
  bool ran = false;
  std::string note;  // why it did not run, when it did not
  double load_s = 0, render_s = 0;
  int frames = 0;
};

// Whether blender and xvfb-run are on the PATH.
bool blender_installed();

// Renders frames 0..frames-1 of `glb`'s first clip at size x size into out_dir/%04d.png, after
// the normalization `n` (asset -> SkelMo's normalized space), seen by `camera`. Returns
// ran = false with a note when Blender is not installed or printed no timing; throws InputError
// when the script is missing from the source tree or out_dir cannot be made.
BlenderRender render_with_blender(const std::string& glb, const std::string& out_dir, int size,
                                  int frames, const Normalization& n,
                                  const BlenderCamera& camera = {});

// The frames render_with_blender wrote, RGB; throws InputError naming a missing or unreadable one.
std::vector<cv::Mat> read_blender_frames(const std::string& out_dir, int frames);

}  // namespace skelmo::render
