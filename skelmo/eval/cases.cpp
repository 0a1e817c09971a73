#include "skelmo/eval/cases.h"

#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <random>

#include "skelmo/asset/gltf_build.h"
#include "skelmo/asset/gltf_clip.h"
#include "skelmo/asset/import.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/data/real_source.h"
#include "skelmo/render/blender.h"
#include "skelmo/render/framing.h"
#include "skelmo/train/draws.h"

namespace skelmo::eval {
namespace {

// An imported character's window: its GLB's clip from the window's first frame, at most
// `frames` frames.
data::ZooDraw draw_real(const Config& config, const data::SampleInfo& info, int frames) {
  const Asset asset = import_asset(info.source, import_options(config.data));
  const Motion clip = sample_clip(asset, info.clip, float(config.data.fps));
  data::ZooDraw draw;
  draw.character.name = info.source;
  draw.character.skeleton = asset.skeleton;
  draw.character.mesh = asset.mesh;
  const int count = std::max(1, std::min(frames, clip.frames - info.start_frame));
  draw.motion = data::window(clip, info.start_frame, count);
  return draw;
}

// The case's camera for Blender, drawn from its seed (Renderer::blender).
render::BlenderCamera blender_camera(const data::SampleInfo& info) {
  std::mt19937_64 rng(train::mix_seed(info.seed, train::hash_text("blender camera")));
  auto uniform = [&](double lo, double hi) {
    return float(std::uniform_real_distribution<double>(lo, hi)(rng));
  };
  const float distance = uniform(1.5, 4.0), focal_mm = uniform(35.0, 85.0),
              height = uniform(0.0, 0.5);
  render::BlenderCamera camera;
  camera.eye = {0.0f, height, distance};
  camera.fov_y_degrees = float(2.0 * std::atan(18.0 / focal_mm) * 180.0 / M_PI);
  return camera;
}

// Replaces the case's frames and cameras by Blender's render of the same motion (the truth
// stays): the character and its motion written as GLB into work_dir, removed after.
void render_with_blender(Case& c, int size, const std::string& work_dir) {
  const std::string dir = work_dir + "/blender-" + c.info.id, glb = dir + "/case.glb";
  create_directories_or_throw(dir, "eval's Blender folder");
  const std::vector<unsigned char> bytes = build_glb(
      c.info.id, c.draw.character.skeleton, c.draw.character.mesh, {{"case", c.draw.motion}});
  write_file_atomic(glb, std::string(bytes.begin(), bytes.end()));
  const render::BlenderCamera camera = blender_camera(c.info);
  const int frames = int(c.video.frames.size());
  const render::BlenderRender r =
      render::render_with_blender(glb, dir + "/frames", size, frames, Normalization{}, camera);
  if (!r.ran) throw InputError("eval --renderer blender: " + r.note);
  c.video.frames = render::read_blender_frames(dir + "/frames", frames);
  c.video.cameras.assign(size_t(frames), camera.camera(size));
  c.camera = {{"renderer", "blender"},
              {"eye", {camera.eye.x(), camera.eye.y(), camera.eye.z()}},
              {"fov_y_degrees", camera.fov_y_degrees}};
  std::filesystem::remove_all(dir);
}

}  // namespace

Case make_case(const Config& config, const data::SampleInfo& info, const EvalOptions& o,
               const std::string& work_dir) {
  Case c;
  c.info = info;
  c.draw = info.source == "zoo" ? data::draw_zoo(info, o.frames, float(config.data.fps))
                                : draw_real(config, info, o.frames);
  if (o.heading != 0)
    c.draw.motion = turned_about_vertical(c.draw.character.skeleton, c.draw.motion,
                                          float(o.heading * M_PI / 180.0));
  // The protocol: front, 2 m, framed on the character; o.framing times its extent in view, at as
  // many times the pixels (the subject keeps its resolution).
  render::VideoOptions video;
  video.frames = o.frames;
  video.size = int(std::lround(o.video_size * o.framing));
  const std::vector<Eigen::Vector3f> rest = c.draw.character.skeleton.rest_positions();
  video.fov_y_degrees = render::framed_fov_degrees(rest, video.distance, o.framing);
  c.video =
      render::render_video(c.draw.character.mesh, c.draw.character.skeleton, c.draw.motion, video);
  if (o.renderer == Renderer::blender) render_with_blender(c, video.size, work_dir);
  // What the sampler reads: the subject framed (sample.frame_subject), or the whole frame.
  const int side = int(config.data.image_size);
  if (config.sample.frame_subject) {
    c.model_frames =
        sample::cut_to_subject(c.video.frames,
                               sample::rest_frame(c.draw.character.mesh, c.draw.character.skeleton,
                                                  config.sample.frame_margin),
                               side, &c.framing);
  } else {
    for (const cv::Mat& frame : c.video.frames) {
      cv::Mat small;
      cv::resize(frame, small, {side, side}, 0, 0, cv::INTER_AREA);
      c.model_frames.push_back(small);
    }
  }
  return c;
}

}  // namespace skelmo::eval
