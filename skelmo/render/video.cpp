#include "skelmo/render/video.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "skelmo/asset/joints_json.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/limits.h"
#include "skelmo/render/preview.h"
#include "skelmo/render/skinned.h"
#include "skelmo/render/views.h"

namespace skelmo::render {
namespace {

Camera camera_at(const VideoOptions& o, int frame, int frames) {
  const Eigen::Vector3f up = Eigen::Vector3f::UnitY();
  switch (o.view) {
    case View::front: {
      const float e = o.elevation_degrees * float(M_PI) / 180.0f;
      return Camera::look_at({0.0f, o.height + o.distance * std::sin(e), o.distance * std::cos(e)},
                             Eigen::Vector3f::Zero(), up, o.fov_y_degrees, o.size, o.size);
    }
    case View::side:  // from the character's left (+X), looking at the origin
      return Camera::look_at({o.distance, o.height, 0.0f}, Eigen::Vector3f::Zero(), up,
                             o.fov_y_degrees, o.size, o.size);
    case View::orbit: {  // once around over the clip, starting in front
      const float a = 2.0f * float(M_PI) * float(frame) / float(std::max(1, frames));
      return Camera::look_at({o.distance * std::sin(a), o.height, o.distance * std::cos(a)},
                             Eigen::Vector3f::Zero(), up, o.fov_y_degrees, o.size, o.size);
    }
  }
  return front_camera(o.size);
}

}  // namespace

Video render_video(const SkinnedMesh& mesh, const Skeleton& skeleton, const Motion& motion,
                   const VideoOptions& options, int size_limit) {
  if (options.size < 1 || options.size > size_limit)
    throw InputError("render: size " + std::to_string(options.size) + " must be in [1, " +
                     std::to_string(size_limit) + "]");
  const int L = std::min(options.frames, motion.frames);
  if (L < 1)
    throw InputError("render: no frames to render (motion has " + std::to_string(motion.frames) +
                     ", asked for " + std::to_string(options.frames) + ")");
  // The frames are held in memory until written: 10,000 frames of 2048 x 2048 are 126 GB.
  const double gib = double(L) * options.size * options.size * 3 / double(uint64_t(1) << 30);
  if (gib > limits().video_gib)
    throw InputError("render: " + std::to_string(L) + " frames of " + std::to_string(options.size) +
                     " x " + std::to_string(options.size) + " pixels are " +
                     std::to_string(int64_t(gib)) + " GiB in memory, more than the " +
                     "run.limits.video_gib limit of " + fmt::format("{:g}", limits().video_gib) +
                     " (fewer frames or a smaller size)");
  RenderMesh posed = to_render_mesh(mesh);
  check_mesh(posed);
  Rasterizer rasterizer;
  Video video;
  video.fps = motion.fps;
  const JointPositions all = joint_positions(skeleton, motion);
  video.joints.frames = L;
  video.joints.joints = all.joints;
  video.joints.xyz.assign(all.xyz.begin(), all.xyz.begin() + size_t(L) * all.joints * 3);
  for (int l = 0; l < L; ++l) {
    pose(posed, mesh, global_transforms(skeleton, motion, l));
    video.cameras.push_back(camera_at(options, l, L));
    video.frames.push_back(
        rasterizer.render(posed, video.cameras.back(), options.render).rgb.clone());
  }
  return video;
}

void write_mp4(const std::string& path, const std::vector<cv::Mat>& frames, float fps) {
  if (frames.empty()) throw InputError(path + ": no frames to write");
  // OpenCV picks the container from the name's extension: the temporary name keeps ".mp4".
  write_atomic_with(path, [&](const std::string& tmp) {
    const std::string named = tmp + ".mp4";
    cv::VideoWriter writer(named, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps,
                           frames[0].size());
    if (!writer.isOpened()) throw InputError(path + ": cannot open for writing as MP4");
    cv::Mat bgr;
    for (const cv::Mat& f : frames) {
      cv::cvtColor(f, bgr, cv::COLOR_RGB2BGR);
      writer.write(bgr);
    }
    writer.release();
    // OpenCV's writer reports no failed write (a full disk): the file is read back instead, and
    // a short one is never renamed into place.
    const bool whole =
        cv::VideoCapture(named, cv::CAP_FFMPEG).get(cv::CAP_PROP_FRAME_COUNT) == frames.size();
    std::error_code ec;
    if (!whole) {
      std::filesystem::remove(named, ec);
      throw InputError(path + ": write failed (the video reads back short: disk full?)");
    }
    std::filesystem::rename(named, tmp, ec);
    if (ec) throw InputError(path + ": write failed (" + ec.message() + ")");
  });
}

void write_video(const std::string& dir, const Video& video, const Skeleton& skeleton,
                 const Normalization& normalization, const VideoFiles& files) {
  create_directories_or_throw(dir, "video output");
  write_mp4(dir + "/video.mp4", video.frames, video.fps);
  if (files.png_frames) {
    create_directories_or_throw(dir + "/frames", "video frames");
    cv::Mat bgr;
    for (size_t l = 0; l < video.frames.size(); ++l) {
      char name[32];
      std::snprintf(name, sizeof name, "/frames/%04zu.png", l);
      cv::cvtColor(video.frames[l], bgr, cv::COLOR_RGB2BGR);
      std::vector<uchar> png;
      cv::imencode(".png", bgr, png);
      write_file_atomic(dir + name, std::string(png.begin(), png.end()));
    }
  }
  nlohmann::json cameras = nlohmann::json::array();
  for (const Camera& c : video.cameras) cameras.push_back(nlohmann::json::parse(c.to_json()));
  const bool moving = video.cameras.size() > 1 &&
                      video.cameras.front().position() != video.cameras.back().position();
  const nlohmann::json camera = moving ? nlohmann::json{{"fps", video.fps}, {"per_frame", cameras}}
                                       : nlohmann::json{{"fps", video.fps}, {"camera", cameras[0]}};
  write_file_atomic(dir + "/camera.json", camera.dump(2) + "\n");
  write_joints_json(dir + "/joints.json", skeleton, video.joints, video.fps, normalization);
  if (files.preview) {
    std::vector<cv::Mat> skeletons;
    for (int l = 0; l < video.joints.frames; ++l)
      skeletons.push_back(skeleton_image(video.cameras[l], video.joints, l, skeleton.parents));
    write_mp4(dir + "/preview.mp4", side_by_side({video.frames, skeletons}), video.fps);
  }
}

}  // namespace skelmo::render
