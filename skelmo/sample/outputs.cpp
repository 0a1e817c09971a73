#include "skelmo/sample/outputs.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "skelmo/asset/bvh.h"
#include "skelmo/asset/gltf_export.h"
#include "skelmo/asset/joints_json.h"
#include "skelmo/core/error.h"
#include "skelmo/render/framing.h"
#include "skelmo/render/preview.h"
#include "skelmo/render/video.h"

namespace skelmo::sample {

void write_motion_files(const std::string& dir, const Asset& asset, const Motion& motion,
                        const JointPositions& joints) {
  GlbExportOptions glb;
  glb.clip_name = kClipName;
  export_glb(asset, motion, dir + "/animated.glb", glb);
  write_bvh(dir + "/motion.bvh", asset.skeleton, motion);
  write_joints_json(dir + "/joints.json", asset.skeleton, joints, motion.fps, asset.normalization);
}

std::vector<cv::Mat> preview_frames(const Asset& asset, const std::vector<cv::Mat>& driving,
                                    const Motion& motion, const JointPositions& generated,
                                    int size) {
  if (driving.empty() || motion.frames < 1)
    throw Error("preview_frames: no driving frames or an empty motion");
  render::VideoOptions options;
  options.frames = motion.frames;
  options.size = size;
  options.render.supersample = 2;
  options.fov_y_degrees =
      render::framed_fov_degrees(asset.skeleton.rest_positions(), options.distance);
  const render::Video result = render::render_video(asset.mesh, asset.skeleton, motion, options);

  std::vector<cv::Mat> left, right;
  for (const cv::Mat& frame : driving) {
    cv::Mat scaled;
    cv::resize(frame, scaled, {size, size}, 0, 0,
               frame.rows > size ? cv::INTER_AREA : cv::INTER_LINEAR);
    left.push_back(scaled);
  }
  const int F = int(result.frames.size());
  for (int l = 0; l < F; ++l) {
    const render::Camera& camera = result.cameras[size_t(l)];
    cv::Mat image(camera.height, camera.width, CV_8UC3, cv::Scalar(250, 250, 250));
    if (l < generated.frames)
      render::draw_skeleton(image, camera, generated, l, asset.skeleton.parents, {170, 170, 170});
    render::draw_skeleton(image, camera, result.joints, l, asset.skeleton.parents);
    right.push_back(image);
  }
  return render::side_by_side({left, result.frames, right});
}

}  // namespace skelmo::sample
