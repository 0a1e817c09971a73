#pragma once
// Cameras of the protocol and the N static views of the rest mesh with per-vertex projections and
// visibility, which the texture-semantic injection samples features at (paper Sec. 4.2, Eq. 1).
#include <cstdint>
#include <vector>

#include "skelmo/render/rasterizer.h"

namespace skelmo::render {

// The driving-video camera (DESIGN.md): at (0, height, distance) looking at the origin, +Y up.
Camera front_camera(int size, float distance = 2.0f, float height = 0.0f,
                    float fov_y_degrees = 50.0f);

// N cameras around and above the origin: azimuths evenly spaced starting in front (+Z),
// elevations alternating between `low` and `high` degrees, all at `distance`.
std::vector<Camera> orbit_cameras(int n, int size, float distance = 2.0f, float low = 10.0f,
                                  float high = 40.0f, float fov_y_degrees = 50.0f);

struct ViewSet {
  std::vector<Camera> cameras;     // [N]
  std::vector<cv::Mat> images;     // [N] RGB
  std::vector<float> projections;  // [N, V, 2] in [-1, 1], grid_sample with align_corners=false
  std::vector<uint8_t> visible;    // [N, V] 1 where the vertex is seen (not occluded, in frame)
};

// Renders the mesh from every camera and decides, per vertex and view, whether the surface seen
// at the vertex's pixel is the vertex itself: its depth is within `tolerance` of the z-buffer.
ViewSet render_views(const RenderMesh& mesh, const std::vector<Camera>& cameras,
                     const RenderOptions& options = {}, float tolerance = 0.01f);

}  // namespace skelmo::render
