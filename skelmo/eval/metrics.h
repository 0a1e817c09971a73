#pragma once
// The evaluator's metrics (paper Sec. 5.1, DESIGN.md "Metrics"), all in normalized units (the
// rest-pose bounding box's largest side is 1) unless a name says otherwise (pixels, units/s).
// Every distance is a plain L2 distance, never squared, except vertex MSE (a mean of squared
// distances, as its name says). Inputs whose sizes disagree throw InputError naming both sizes.
// torch-free.
#include <cstdint>
#include <vector>

#include "skelmo/asset/motion.h"
#include "skelmo/asset/surface.h"
#include "skelmo/render/camera.h"

namespace skelmo::eval {

using PointSequence = std::vector<Points>;  // [L][V] one point set per frame

// MPJPE: mean over frames and joints of |predicted - truth| (paper Sec. 5.1). [L, J, 3] each.
// `joint_mask` [J] (1 = real joint) restricts the mean to real joints; empty: every joint.
double mpjpe(const JointPositions& predicted, const JointPositions& truth,
             const std::vector<uint8_t>& joint_mask = {});

// Root-aligned MPJPE: the same after each frame of both is moved so that joint `root` is at the
// origin: errors of place (travel, depth) removed, of pose and turn kept. [L, J, 3] each.
double root_aligned_mpjpe(const JointPositions& predicted, const JointPositions& truth,
                          int root = 0);

// Which way the body faces, whatever the character: per frame, the turn about the vertical that
// best aligns the predicted joints to the true ones (each about its own centroid, least squares
// over the horizontal components), its size in degrees [0, 180], averaged over frames. 0 for a
// prediction that faces the truth's way; a side view read as a front one is about 90.
double heading_error_degrees(const JointPositions& predicted, const JointPositions& truth);

// Symmetric Chamfer distance between two point sets: the mean over a of the distance to its
// nearest b, and the mean over b of the distance to its nearest a, averaged:
//   CD(A, B) = ( mean_a min_b |a - b| + mean_b min_a |a - b| ) / 2   (plain, not squared).
// Exact nearest neighbours (a k-d tree), so it costs O((|A| + |B|) log) per call.
double chamfer(const Points& a, const Points& b);

// The mesh skinned with every frame of `motion` (skin_vertices of asset/motion.h). [L][V]
PointSequence skinned_vertices(const SkinnedMesh& mesh, const Skeleton& skeleton,
                               const Motion& motion);

// Surface CD (paper Sec. 5.1): per frame, chamfer() between `samples` placed on the predicted and
// on the true posing of the same mesh, averaged over frames. Both [L][V] of one mesh.
double surface_chamfer(const PointSequence& predicted, const PointSequence& truth,
                       const std::vector<Eigen::Vector3i>& faces, const SurfaceSamples& samples);
// The same from motions of one skeleton: `points` (eval.chamfer_points) samples drawn on the rest
// mesh from `seed`.
double surface_chamfer(const SkinnedMesh& mesh, const Skeleton& skeleton, const Motion& predicted,
                       const Motion& truth, int points, uint64_t seed = 0);

// Table 3 metrics on two skinnings of the same mesh (the predicted rig may be another skeleton):
// vertex MSE = mean over frames and vertices of |predicted_v - truth_v|^2 (squared);
// vertex CD = per frame chamfer() of the two vertex sets (correspondence ignored), averaged.
double vertex_mse(const PointSequence& predicted, const PointSequence& truth);
double vertex_chamfer(const PointSequence& predicted, const PointSequence& truth);

// Bone stretching of raw (pre-IK) positions: mean over frames and bones (every non-root joint j
// and its parent) of | |p_j - p_parent| - rest length |, in units (not relative to the length).
double bone_length_error(const JointPositions& positions, const Skeleton& skeleton);

// Foot sliding in units/s. `feet` [C] joint indices; `contacts` [L * C] frame-major, 1 where the
// true foot is on the ground (zoo::foot_contacts of the ground truth). Over every step t -> t+1
// where the true foot is in contact at both frames: the predicted foot's horizontal (x, z)
// displacement times `fps`, averaged over those steps and feet. 0 when there are none.
double foot_sliding(const JointPositions& predicted, const std::vector<int>& feet,
                    const std::vector<uint8_t>& contacts, float fps);

// Acceleration jitter in units/s^2: mean over frames 1..L-2 and joints of
// |p[t+1] - 2 p[t] + p[t-1]| * fps^2. 0 for fewer than 3 frames.
double acceleration_jitter(const JointPositions& positions, float fps);

// 2D reprojection error in pixels: mean over frames and joints of the image distance between the
// projections of predicted and true joints. `cameras` has one camera per frame or one for all;
// a joint pair with either point at or behind the camera plane (z <= 1e-6) is left out.
double reprojection_error(const JointPositions& predicted, const JointPositions& truth,
                          const std::vector<render::Camera>& cameras);

}  // namespace skelmo::eval
