#include "skelmo/eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "skelmo/core/error.h"

namespace skelmo::eval {
namespace {

void check_same(const JointPositions& a, const JointPositions& b, const char* what) {
  if (a.frames != b.frames || a.joints != b.joints)
    throw InputError(std::string(what) + ": predicted positions are [" + std::to_string(a.frames) +
                     ", " + std::to_string(a.joints) + "], true ones [" + std::to_string(b.frames) +
                     ", " + std::to_string(b.joints) + "]");
  if (a.xyz.size() != size_t(a.frames) * a.joints * 3 || b.xyz.size() != a.xyz.size())
    throw InputError(std::string(what) + ": positions hold " + std::to_string(a.xyz.size()) +
                     " and " + std::to_string(b.xyz.size()) + " floats, not frames*joints*3");
}

void check_same(const PointSequence& a, const PointSequence& b, const char* what) {
  if (a.size() != b.size())
    throw InputError(std::string(what) + ": predicted sequence has " + std::to_string(a.size()) +
                     " frames, true one " + std::to_string(b.size()));
}

// Exact nearest neighbours in 3D: an implicit k-d tree over an index array, each node the median
// of its range along the range's widest axis.
class KdTree {
 public:
  explicit KdTree(const Points& points)
      : points_(points), index_(points.size()), axis_(points.size(), 0) {
    std::iota(index_.begin(), index_.end(), 0);
    build(0, static_cast<int>(index_.size()));
  }

  // Squared distance from q to its nearest point (+inf for an empty set).
  float nearest_squared(const Eigen::Vector3f& q) const {
    float best = std::numeric_limits<float>::infinity();
    search(0, static_cast<int>(index_.size()), q, best);
    return best;
  }

 private:
  static constexpr int kLeaf = 8;

  void build(int lo, int hi) {
    if (hi - lo <= kLeaf) return;
    Eigen::Vector3f low = points_[index_[lo]], high = low;
    for (int i = lo + 1; i < hi; ++i) {
      low = low.cwiseMin(points_[index_[i]]);
      high = high.cwiseMax(points_[index_[i]]);
    }
    int axis = 0;
    (high - low).maxCoeff(&axis);
    const int mid = (lo + hi) / 2;
    std::nth_element(index_.begin() + lo, index_.begin() + mid, index_.begin() + hi,
                     [&](int a, int b) { return points_[a][axis] < points_[b][axis]; });
    axis_[mid] = static_cast<int8_t>(axis);
    build(lo, mid);
    build(mid + 1, hi);
  }

  void search(int lo, int hi, const Eigen::Vector3f& q, float& best) const {
    if (hi - lo <= kLeaf) {
      for (int i = lo; i < hi; ++i) best = std::min(best, (points_[index_[i]] - q).squaredNorm());
      return;
    }
    const int mid = (lo + hi) / 2;
    const Eigen::Vector3f& p = points_[index_[mid]];
    best = std::min(best, (p - q).squaredNorm());
    const float diff = q[axis_[mid]] - p[axis_[mid]];
    if (diff < 0) {
      search(lo, mid, q, best);
      if (diff * diff < best) search(mid + 1, hi, q, best);
    } else {
      search(mid + 1, hi, q, best);
      if (diff * diff < best) search(lo, mid, q, best);
    }
  }

  const Points& points_;
  std::vector<int> index_;
  std::vector<int8_t> axis_;  // split axis of the node whose median sits at this index position
};

// Mean over a of the distance to the nearest point of `tree`.
double mean_nearest(const Points& a, const KdTree& tree) {
  double sum = 0;
  for (const Eigen::Vector3f& p : a) sum += std::sqrt(double(tree.nearest_squared(p)));
  return sum / double(a.size());
}

}  // namespace

double mpjpe(const JointPositions& predicted, const JointPositions& truth,
             const std::vector<uint8_t>& joint_mask) {
  check_same(predicted, truth, "mpjpe");
  if (!joint_mask.empty() && int(joint_mask.size()) != truth.joints)
    throw InputError("mpjpe: joint mask has " + std::to_string(joint_mask.size()) +
                     " entries, the positions " + std::to_string(truth.joints) + " joints");
  double sum = 0;
  int64_t count = 0;
  for (int l = 0; l < truth.frames; ++l)
    for (int j = 0; j < truth.joints; ++j) {
      if (!joint_mask.empty() && !joint_mask[j]) continue;
      sum += (predicted.at(l, j) - truth.at(l, j)).cast<double>().norm();
      ++count;
    }
  if (count == 0) throw InputError("mpjpe: no frames or no real joints to average over");
  return sum / double(count);
}

double root_aligned_mpjpe(const JointPositions& predicted, const JointPositions& truth, int root) {
  check_same(predicted, truth, "root_aligned_mpjpe");
  if (root < 0 || root >= truth.joints)
    throw InputError("root_aligned_mpjpe: root " + std::to_string(root) + " of " +
                     std::to_string(truth.joints) + " joints");
  JointPositions p = predicted, t = truth;
  for (int l = 0; l < truth.frames; ++l) {
    const Eigen::Vector3f p_root = predicted.at(l, root), t_root = truth.at(l, root);
    for (int j = 0; j < truth.joints; ++j) {
      p.at(l, j) -= p_root;
      t.at(l, j) -= t_root;
    }
  }
  return mpjpe(p, t);
}

double heading_error_degrees(const JointPositions& predicted, const JointPositions& truth) {
  check_same(predicted, truth, "heading_error_degrees");
  if (truth.frames == 0 || truth.joints == 0)
    throw InputError("heading_error_degrees: no frames or no joints");
  double sum = 0;
  for (int l = 0; l < truth.frames; ++l) {
    Eigen::Vector3d p_mean = Eigen::Vector3d::Zero(), t_mean = Eigen::Vector3d::Zero();
    for (int j = 0; j < truth.joints; ++j) {
      p_mean += predicted.at(l, j).cast<double>();
      t_mean += truth.at(l, j).cast<double>();
    }
    p_mean /= truth.joints;
    t_mean /= truth.joints;
    // The turn x' = x cos + z sin, z' = z cos - x sin of p that maximizes sum p' . t.
    double along = 0, across = 0;
    for (int j = 0; j < truth.joints; ++j) {
      const Eigen::Vector3d p = predicted.at(l, j).cast<double>() - p_mean,
                            t = truth.at(l, j).cast<double>() - t_mean;
      along += p.x() * t.x() + p.z() * t.z();
      across += p.z() * t.x() - p.x() * t.z();
    }
    sum += std::abs(std::atan2(across, along)) * 180.0 / M_PI;
  }
  return sum / truth.frames;
}

double chamfer(const Points& a, const Points& b) {
  if (a.empty() || b.empty())
    throw InputError("chamfer: point sets of " + std::to_string(a.size()) + " and " +
                     std::to_string(b.size()) + " points; both must be non-empty");
  const KdTree tree_a(a), tree_b(b);
  return 0.5 * (mean_nearest(a, tree_b) + mean_nearest(b, tree_a));
}

PointSequence skinned_vertices(const SkinnedMesh& mesh, const Skeleton& skeleton,
                               const Motion& motion) {
  PointSequence out;
  out.reserve(motion.frames);
  for (int l = 0; l < motion.frames; ++l)
    out.push_back(skin_vertices(mesh, global_transforms(skeleton, motion, l)));
  return out;
}

double surface_chamfer(const PointSequence& predicted, const PointSequence& truth,
                       const std::vector<Eigen::Vector3i>& faces, const SurfaceSamples& samples) {
  check_same(predicted, truth, "surface_chamfer");
  if (truth.empty()) throw InputError("surface_chamfer: no frames");
  double sum = 0;
  for (size_t l = 0; l < truth.size(); ++l) {
    if (predicted[l].size() != truth[l].size())
      throw InputError("surface_chamfer: frame " + std::to_string(l) + " has " +
                       std::to_string(predicted[l].size()) + " predicted and " +
                       std::to_string(truth[l].size()) + " true vertices (one mesh expected)");
    sum += chamfer(samples.place(predicted[l], faces), samples.place(truth[l], faces));
  }
  return sum / double(truth.size());
}

double surface_chamfer(const SkinnedMesh& mesh, const Skeleton& skeleton, const Motion& predicted,
                       const Motion& truth, int points, uint64_t seed) {
  const SurfaceSamples samples = sample_surface(mesh.vertices, mesh.faces, points, seed);
  return surface_chamfer(skinned_vertices(mesh, skeleton, predicted),
                         skinned_vertices(mesh, skeleton, truth), mesh.faces, samples);
}

double vertex_mse(const PointSequence& predicted, const PointSequence& truth) {
  check_same(predicted, truth, "vertex_mse");
  double sum = 0;
  int64_t count = 0;
  for (size_t l = 0; l < truth.size(); ++l) {
    if (predicted[l].size() != truth[l].size())
      throw InputError("vertex_mse: frame " + std::to_string(l) + " has " +
                       std::to_string(predicted[l].size()) + " predicted and " +
                       std::to_string(truth[l].size()) + " true vertices");
    for (size_t v = 0; v < truth[l].size(); ++v)
      sum += (predicted[l][v] - truth[l][v]).cast<double>().squaredNorm();
    count += int64_t(truth[l].size());
  }
  if (count == 0) throw InputError("vertex_mse: no frames or no vertices");
  return sum / double(count);
}

double vertex_chamfer(const PointSequence& predicted, const PointSequence& truth) {
  check_same(predicted, truth, "vertex_chamfer");
  if (truth.empty()) throw InputError("vertex_chamfer: no frames");
  double sum = 0;
  for (size_t l = 0; l < truth.size(); ++l) sum += chamfer(predicted[l], truth[l]);
  return sum / double(truth.size());
}

double bone_length_error(const JointPositions& positions, const Skeleton& skeleton) {
  if (positions.joints != skeleton.num_joints())
    throw InputError("bone_length_error: positions have " + std::to_string(positions.joints) +
                     " joints, the skeleton " + std::to_string(skeleton.num_joints()));
  const Points rest = skeleton.rest_positions();
  double sum = 0;
  int64_t count = 0;
  for (int l = 0; l < positions.frames; ++l)
    for (int j = 0; j < positions.joints; ++j) {
      const int p = skeleton.parents[j];
      if (p < 0) continue;
      const double length = (positions.at(l, j) - positions.at(l, p)).cast<double>().norm();
      sum += std::abs(length - double((rest[j] - rest[p]).norm()));
      ++count;
    }
  return count ? sum / double(count) : 0.0;
}

double foot_sliding(const JointPositions& predicted, const std::vector<int>& feet,
                    const std::vector<uint8_t>& contacts, float fps) {
  const size_t C = feet.size();
  if (contacts.size() != size_t(predicted.frames) * C)
    throw InputError("foot_sliding: " + std::to_string(contacts.size()) + " contact flags for " +
                     std::to_string(predicted.frames) + " frames and " + std::to_string(C) +
                     " feet (frames * feet expected)");
  for (int f : feet)
    if (f < 0 || f >= predicted.joints)
      throw InputError("foot_sliding: foot joint " + std::to_string(f) + " is not one of the " +
                       std::to_string(predicted.joints) + " joints");
  double sum = 0;
  int64_t count = 0;
  for (int l = 0; l + 1 < predicted.frames; ++l)
    for (size_t c = 0; c < C; ++c) {
      if (!contacts[l * C + c] || !contacts[(l + 1) * C + c]) continue;
      const Eigen::Vector3f d = predicted.at(l + 1, feet[c]) - predicted.at(l, feet[c]);
      sum += std::hypot(double(d.x()), double(d.z())) * fps;
      ++count;
    }
  return count ? sum / double(count) : 0.0;
}

double acceleration_jitter(const JointPositions& positions, float fps) {
  if (positions.frames < 3) return 0.0;
  double sum = 0;
  for (int l = 1; l + 1 < positions.frames; ++l)
    for (int j = 0; j < positions.joints; ++j)
      sum += (positions.at(l + 1, j) - 2 * positions.at(l, j) + positions.at(l - 1, j))
                 .cast<double>()
                 .norm();
  return sum / double(positions.frames - 2) / double(positions.joints) * double(fps) * fps;
}

double reprojection_error(const JointPositions& predicted, const JointPositions& truth,
                          const std::vector<render::Camera>& cameras) {
  check_same(predicted, truth, "reprojection_error");
  if (cameras.size() != 1 && int(cameras.size()) != truth.frames)
    throw InputError("reprojection_error: " + std::to_string(cameras.size()) + " cameras for " +
                     std::to_string(truth.frames) + " frames (one, or one per frame)");
  double sum = 0;
  int64_t count = 0;
  for (int l = 0; l < truth.frames; ++l) {
    const render::Camera& camera = cameras[cameras.size() == 1 ? 0 : l];
    for (int j = 0; j < truth.joints; ++j) {
      const Eigen::Vector3f a = camera.to_camera(predicted.at(l, j));
      const Eigen::Vector3f b = camera.to_camera(truth.at(l, j));
      if (a.z() <= 1e-6f || b.z() <= 1e-6f) continue;
      sum += (camera.project_camera(a) - camera.project_camera(b)).cast<double>().norm();
      ++count;
    }
  }
  return count ? sum / double(count) : 0.0;
}

}  // namespace skelmo::eval
