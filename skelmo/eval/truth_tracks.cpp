#include "skelmo/eval/truth_tracks.h"

#include <cmath>
#include <string>

#include "skelmo/core/error.h"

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

JointPositions truth_positions(const JointPositions& truth, const std::vector<float>& rest,
                               TruthTracks mode) {
  const int F = truth.frames, J = truth.joints;
  if (int(rest.size()) != J * 3 || mode == TruthTracks::off)
    throw Error("truth_positions: " + std::to_string(rest.size()) + " rest values for " +
                std::to_string(J) + " joints, mode " + to_string(mode));
  std::vector<Eigen::Vector3f> rest_joints(static_cast<size_t>(J));
  for (int j = 0; j < J; ++j)
    rest_joints[size_t(j)] = {rest[size_t(3 * j)], rest[size_t(3 * j + 1)],
                              rest[size_t(3 * j + 2)]};
  const auto positions = followed(truth, rest_joints, mode);
  JointPositions out;
  out.frames = F;
  out.joints = J;
  for (const auto& frame : positions)
    for (const Eigen::Vector3f& p : frame) out.xyz.insert(out.xyz.end(), {p.x(), p.y(), p.z()});
  return out;
}

}  // namespace skelmo::eval
