#include "skelmo/eval/truth_tracks.h"

#include <torch/torch.h>

#include <cmath>

#include "skelmo/model/video.h"

namespace skelmo::eval {
namespace {

Eigen::Vector3f centroid(const std::vector<Eigen::Vector3f>& points) {
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  for (const auto& p : points) sum += p;
  return sum / float(points.size());
}

// The positions the tracks follow, [F][J]: the truth, or the rest moved rigidly after it.
std::vector<std::vector<Eigen::Vector3f>> followed(const JointPositions& truth,
                                                   const std::vector<Eigen::Vector3f>& rest,
                                                   TruthTracks mode) {
  const int F = truth.frames, J = truth.joints;
  std::vector<std::vector<Eigen::Vector3f>> out(
      static_cast<size_t>(F), std::vector<Eigen::Vector3f>(static_cast<size_t>(J)));
  const Eigen::Vector3f rest_centre = centroid(rest);
  Eigen::Vector3f first_centre = Eigen::Vector3f::Zero();
  for (int l = 0; l < F; ++l) {
    std::vector<Eigen::Vector3f> frame(static_cast<size_t>(J));
    for (int j = 0; j < J; ++j) frame[size_t(j)] = truth.at(l, j);
    if (mode == TruthTracks::joints) {
      out[size_t(l)] = frame;
      continue;
    }
    const Eigen::Vector3f centre = centroid(frame);
    if (l == 0) first_centre = centre;
    // max over h of sum e . R(h) d, R(h) taking (x, z) to (x cos h + z sin h, -x sin h + z cos h)
    double along = 0, across = 0;
    for (int j = 0; j < J; ++j) {
      const Eigen::Vector3f d = rest[size_t(j)] - rest_centre, e = frame[size_t(j)] - centre;
      along += e.x() * d.x() + e.z() * d.z();
      across += e.x() * d.z() - e.z() * d.x();
    }
    const float h = mode == TruthTracks::travel ? 0.0f : float(std::atan2(across, along));
    const float c = std::cos(h), s = std::sin(h);
    const Eigen::Vector3f at = mode == TruthTracks::turn ? first_centre : centre;
    for (int j = 0; j < J; ++j) {
      const Eigen::Vector3f d = rest[size_t(j)] - rest_centre;
      out[size_t(l)][size_t(j)] =
          at + Eigen::Vector3f(c * d.x() + s * d.z(), d.y(), -s * d.x() + c * d.z());
    }
  }
  return out;
}

}  // namespace

const char* to_string(TruthTracks mode) {
  switch (mode) {
    case TruthTracks::off:
      return "off";
    case TruthTracks::joints:
      return "joints";
    case TruthTracks::rigid:
      return "rigid";
    case TruthTracks::turn:
      return "turn";
    case TruthTracks::travel:
      return "travel";
  }
  return "?";
}

std::vector<float> truth_tracks(const render::Video& video, const std::vector<float>& rest,
                                int image_size, TruthTracks mode) {
  const JointPositions& truth = video.joints;
  const int64_t F = truth.frames, J = truth.joints;
  TORCH_CHECK(int64_t(rest.size()) == J * 3 && int64_t(video.cameras.size()) >= F && F > 0,
              "truth_tracks: ", rest.size(), " rest values, ", video.cameras.size(),
              " cameras for ", F, " frames of ", J, " joints");
  std::vector<Eigen::Vector3f> rest_joints(static_cast<size_t>(J));
  for (int64_t j = 0; j < J; ++j)
    rest_joints[size_t(j)] = {rest[size_t(3 * j)], rest[size_t(3 * j + 1)],
                              rest[size_t(3 * j + 2)]};
  const auto positions = followed(truth, rest_joints, mode);
  const auto start = model::joint_grid_place(torch::tensor(rest).view({1, J, 3}),
                                             torch::ones({1, J}, torch::kBool), image_size)[0];
  const auto s = start.accessor<float, 2>();
  auto tracks = torch::zeros({F, J, 3});
  auto t = tracks.accessor<float, 3>();
  const auto pixels = [&](int64_t l, int64_t j) {  // (col, row) in the image_size px video
    const render::Camera& camera = video.cameras[size_t(l)];
    return Eigen::Vector2f(camera.project(positions[size_t(l)][size_t(j)]) *
                           (float(image_size) / float(camera.width)));
  };
  for (int64_t l = 0; l < F; ++l) {
    for (int64_t j = 0; j < J; ++j) {
      const Eigen::Vector2f moved = pixels(l, j) - pixels(0, j);
      t[l][j][0] = s[j][0] + moved.y();
      t[l][j][1] = s[j][1] + moved.x();
      const bool inside = t[l][j][0] >= 0 && t[l][j][0] <= float(image_size - 1) &&
                          t[l][j][1] >= 0 && t[l][j][1] <= float(image_size - 1);
      t[l][j][2] = inside ? 1.0f : 0.0f;
    }
  }
  return {tracks.data_ptr<float>(), tracks.data_ptr<float>() + tracks.numel()};
}

}  // namespace skelmo::eval
