#include "skelmo/render/views.h"

#include <algorithm>
#include <cmath>

#include "skelmo/render/framing.h"

namespace skelmo::render {

Camera front_camera(int size, float distance, float height, float fov_y_degrees) {
  return Camera::look_at({0.0f, height, distance}, Eigen::Vector3f::Zero(),
                         Eigen::Vector3f::UnitY(), fov_y_degrees, size, size);
}

float frame_half_extent(const std::vector<Eigen::Vector3f>& rest_joints) {
  float extent = 0.0f;
  for (const Eigen::Vector3f& p : rest_joints)
    extent = std::max({extent, std::hypot(p.x(), p.z()), std::abs(p.y())});
  return std::max(kFrameMargin * extent, kMinFrameHalfExtent);
}

float framed_fov_degrees(const std::vector<Eigen::Vector3f>& rest_joints, float distance,
                         float scale) {
  const float half = scale * frame_half_extent(rest_joints);
  return 2.0f * std::atan(half / distance) * 180.0f / float(M_PI);
}

std::vector<Camera> orbit_cameras(int n, int size, float distance, float low, float high,
                                  float fov_y_degrees) {
  std::vector<Camera> cameras;
  for (int i = 0; i < n; ++i) {
    const float azimuth = 2.0f * float(M_PI) * float(i) / float(n);
    const float elevation = (i % 2 == 0 ? low : high) * float(M_PI) / 180.0f;
    const Eigen::Vector3f eye(distance * std::cos(elevation) * std::sin(azimuth),
                              distance * std::sin(elevation),
                              distance * std::cos(elevation) * std::cos(azimuth));
    cameras.push_back(Camera::look_at(eye, Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitY(),
                                      fov_y_degrees, size, size));
  }
  return cameras;
}

ViewSet render_views(const RenderMesh& mesh, const std::vector<Camera>& cameras,
                     const RenderOptions& options, float tolerance) {
  const size_t N = cameras.size(), V = mesh.positions.size();
  ViewSet set;
  set.cameras = cameras;
  set.projections.assign(N * V * 2, 0.0f);
  set.visible.assign(N * V, 0);
  Rasterizer rasterizer;
  for (size_t i = 0; i < N; ++i) {
    const Camera& cam = cameras[i];
    const Frame& frame = rasterizer.render(mesh, cam, options);
    for (size_t v = 0; v < V; ++v) {
      const Eigen::Vector3f c = cam.to_camera(mesh.positions[v]);
      if (!(c.z() > options.near)) continue;
      const Eigen::Vector2f uv = cam.project_camera(c);
      set.projections[(i * V + v) * 2] = 2.0f * uv.x() / float(cam.width) - 1.0f;
      set.projections[(i * V + v) * 2 + 1] = 2.0f * uv.y() / float(cam.height) - 1.0f;
      const int x = int(std::floor(uv.x())), y = int(std::floor(uv.y()));
      if (x < 0 || y < 0 || x >= cam.width || y >= cam.height) continue;
      // A vertex on a silhouette may fall on a background pixel: nothing hides it there.
      set.visible[i * V + v] = c.z() <= frame.depth.at<float>(y, x) + tolerance;
    }
    set.images.push_back(frame.rgb.clone());
  }
  return set;
}

}  // namespace skelmo::render
