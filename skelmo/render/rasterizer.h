#pragma once
// A CPU triangle rasterizer for driving videos, static views and previews.
// Two passes: (1) every triangle writes depth, triangle id and perspective-correct barycentrics
// into a G-buffer (z-buffer test, near-plane clipping); (2) each covered pixel is shaded once
// (texture, vertex colour, Lambert + ambient), so overdraw costs no shading.
// Images are cv::Mat in RGB order (as textures and tensors; convert to BGR only where OpenCV
// writes files); colours given as Eigen vectors are RGB in [0, 1].
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "skelmo/render/camera.h"

namespace skelmo::render {

struct Material {
  Eigen::Vector3f base_color{0.8f, 0.8f, 0.8f};  // RGB; multiplies the texture (glTF)
  cv::Mat texture;                               // CV_8UC3 RGB, or empty
};

// What the rasterizer draws, in world space. Optional arrays are empty or have one entry per
// vertex (normals, uvs, colors) or per face (face_materials).
struct RenderMesh {
  std::vector<Eigen::Vector3f> positions;  // [V]
  std::vector<Eigen::Vector3i> faces;      // [F] vertex indices
  std::vector<Eigen::Vector3f> normals;    // [V] or empty: flat face normals
  std::vector<Eigen::Vector2f> uvs;        // [V] glTF convention: (0, 0) is the image's top left
  std::vector<Eigen::Vector3f> colors;     // [V] RGB, multiplies the material colour
  std::vector<int> face_materials;         // [F] or empty: material 0
  std::vector<Material> materials;         // or empty: one grey material
};

struct RenderOptions {
  Eigen::Vector3f background{1.0f, 1.0f, 1.0f};  // RGB
  cv::Mat background_image;                      // RGB, resized to the image; replaces the colour
  Eigen::Vector3f light_direction{-0.4f, 0.6f, 0.7f};  // world space, towards the light
  float ambient = 0.35f, diffuse = 0.65f;
  bool shading = true;  // false: unlit material colours
  bool cull_back_faces =
      false;            // true: skip triangles facing away (glTF front = counter-clockwise)
  int supersample = 1;  // render at k x k samples per pixel, then average
  float near = 0.01f;   // triangles are clipped at this camera depth
};

struct Frame {
  cv::Mat rgb;          // CV_8UC3 RGB
  cv::Mat depth;        // CV_32F camera-space z; +inf where nothing was drawn
  cv::Mat mask;         // CV_8U 255 where covered
  cv::Mat triangle;     // CV_32S face index; -1 where nothing was drawn
  cv::Mat barycentric;  // CV_32FC2 (b1, b2) of the face's vertices 1 and 2 (b0 = 1 - b1 - b2)
};

// Throws InputError for a mesh that cannot be drawn (no triangles, an index out of range,
// array sizes that disagree); `what` names the mesh in the message.
void check_mesh(const RenderMesh& mesh, const std::string& what = "mesh");

// Keeps its buffers between calls: a video's frames then cost no allocation (fresh pages
// dominated the frame time at 256x256). The returned frame is overwritten by the next call.
class Rasterizer {
 public:
  // Renders with `camera` (its size is the output size). The mesh must pass check_mesh.
  const Frame& render(const RenderMesh& mesh, const Camera& camera,
                      const RenderOptions& options = {});

 private:
  Frame frame_, samples_;  // samples_: the k x k supersampled frame
  std::vector<Eigen::Vector3f> camera_positions_, screen_positions_;  // [V] scratch
};

// One-off render (allocates its own buffers).
Frame render(const RenderMesh& mesh, const Camera& camera, const RenderOptions& options = {});

}  // namespace skelmo::render
