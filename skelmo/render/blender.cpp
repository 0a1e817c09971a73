#include "skelmo/render/blender.h"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "skelmo/core/build_info.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/subprocess.h"

namespace skelmo::render {
namespace {

// The script, run from the source tree this binary was built from. A missing file is refused
// rather than reported as "not run": it means a broken checkout, not a machine without Blender.
std::string blender_script() {
  const std::string path = source_dir() + "/scripts/blender_render.py";
  if (!std::filesystem::is_regular_file(path))
    throw InputError(path +
                     ": no such file (SkelMo's Blender render script, read from the source tree "
                     "this binary was built from)");
  return path;
}

std::string frame_path(const std::string& dir, int frame) {
  char name[16];
  std::snprintf(name, sizeof name, "%04d.png", frame);
  return (std::filesystem::path(dir) / name).string();
}

}  // namespace

Camera BlenderCamera::camera(int size) const {
  return Camera::look_at(eye, Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitY(), fov_y_degrees,
                         size, size);
}

bool blender_installed() {
  return std::system("command -v blender >/dev/null && command -v xvfb-run >/dev/null") == 0;
}

BlenderRender render_with_blender(const std::string& glb, const std::string& out_dir, int size,
                                  int frames, const Normalization& n, const BlenderCamera& camera) {
  BlenderRender r;
  if (!blender_installed()) {
    r.note = "blender or xvfb-run not installed (scripts/setup.sh --bench installs them)";
    return r;
  }
  const std::string script = blender_script();
  create_directories_or_throw(out_dir, "blender frames");
  const auto number = [](double x) { return fmt::format("{:.9g}", x); };
  const ProcessResult run = run_process({"xvfb-run",
                                         "-a",
                                         "blender",
                                         "-b",
                                         "--factory-startup",
                                         "--python",
                                         script,
                                         "--",
                                         glb,
                                         out_dir,
                                         std::to_string(size),
                                         std::to_string(frames),
                                         number(n.scale),
                                         number(n.translation.x()),
                                         number(n.translation.y()),
                                         number(n.translation.z()),
                                         number(camera.eye.x()),
                                         number(camera.eye.y()),
                                         number(camera.eye.z()),
                                         number(camera.fov_y_degrees)});
  std::istringstream lines(run.output);
  for (std::string line; std::getline(lines, line);)
    if (std::sscanf(line.c_str(), "SKELMO_BLENDER load_s=%lf render_s=%lf frames=%d", &r.load_s,
                    &r.render_s, &r.frames) == 3)
      r.ran = true;
  if (!r.ran) r.note = "blender ran but printed no timing (see " + script + ")";
  return r;
}

std::vector<cv::Mat> read_blender_frames(const std::string& out_dir, int frames) {
  std::vector<cv::Mat> out;
  for (int f = 0; f < frames; ++f) {
    const std::string path = frame_path(out_dir, f);
    cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
    if (bgr.empty()) throw InputError(path + ": Blender's frame is missing or unreadable");
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    out.push_back(rgb);
  }
  return out;
}

}  // namespace skelmo::render
