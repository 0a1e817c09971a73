#pragma once
// Points on a mesh's surface, drawn by area: what the surface metrics compare (eval/metrics.h)
// and what the fit skins and projects (fit/rig.h). torch-free.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace skelmo {

using Points = std::vector<Eigen::Vector3f>;  // [V] or [P] xyz

// A fixed set of points on a triangle mesh, each a face and barycentric coordinates, drawn with
// probability proportional to the face's area in the mesh it was drawn on (the rest pose). The
// same set placed on two posings of the mesh gives corresponding surface points.
struct SurfaceSamples {
  std::vector<int> faces;                     // [P]
  std::vector<Eigen::Vector2f> barycentrics;  // [P] (b1, b2); b0 = 1 - b1 - b2
  Points place(const Points& vertices,        // [V] one posing of the mesh
               const std::vector<Eigen::Vector3i>& mesh_faces) const;  // -> [P]
};
// `points` samples from `seed` (the same seed gives the same samples). Throws InputError for a
// mesh without area or points < 1.
SurfaceSamples sample_surface(const Points& vertices, const std::vector<Eigen::Vector3i>& faces,
                              int points, uint64_t seed = 0);

}  // namespace skelmo
