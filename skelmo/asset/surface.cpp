#include "skelmo/asset/surface.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "skelmo/core/error.h"

namespace skelmo {
namespace {

// A uniform double in [0, 1) from the top 53 bits: the same on every standard library.
double uniform01(std::mt19937_64& rng) {
  return double(rng() >> 11) * 0x1.0p-53;
}

}  // namespace

Points SurfaceSamples::place(const Points& vertices,
                             const std::vector<Eigen::Vector3i>& mesh_faces) const {
  Points out(faces.size());
  for (size_t i = 0; i < faces.size(); ++i) {
    const Eigen::Vector3i& f = mesh_faces.at(faces[i]);
    const Eigen::Vector2f& b = barycentrics[i];
    out[i] =
        (1 - b[0] - b[1]) * vertices.at(f[0]) + b[0] * vertices.at(f[1]) + b[1] * vertices.at(f[2]);
  }
  return out;
}

SurfaceSamples sample_surface(const Points& vertices, const std::vector<Eigen::Vector3i>& faces,
                              int points, uint64_t seed) {
  if (points < 1)
    throw InputError("sample_surface: points is " + std::to_string(points) +
                     "; it must be at least 1");
  std::vector<double> cumulative(faces.size());
  double total = 0;
  for (size_t f = 0; f < faces.size(); ++f) {
    for (int k = 0; k < 3; ++k)
      if (faces[f][k] < 0 || faces[f][k] >= int(vertices.size()))
        throw InputError("sample_surface: face " + std::to_string(f) + " indexes vertex " +
                         std::to_string(faces[f][k]) + " of " + std::to_string(vertices.size()));
    const Eigen::Vector3f& a = vertices[faces[f][0]];
    total += 0.5 * double((vertices[faces[f][1]] - a).cross(vertices[faces[f][2]] - a).norm());
    cumulative[f] = total;
  }
  if (!(total > 0))
    throw InputError("sample_surface: the mesh of " + std::to_string(faces.size()) +
                     " faces has no area to sample");
  SurfaceSamples s;
  std::mt19937_64 rng(seed);
  for (int i = 0; i < points; ++i) {
    const double u = uniform01(rng) * total;
    const int f = std::min(
        int(std::upper_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin()),
        int(faces.size()) - 1);
    // Uniform on the triangle: b0 = 1 - sqrt(r1), b1 = sqrt(r1) (1 - r2), b2 = sqrt(r1) r2.
    const double r1 = std::sqrt(uniform01(rng)), r2 = uniform01(rng);
    s.faces.push_back(f);
    s.barycentrics.emplace_back(float(r1 * (1 - r2)), float(r1 * r2));
  }
  return s;
}

}  // namespace skelmo
