#pragma once
// A skinned triangle mesh: all of an asset's meshes and primitives merged into one, each face
// keeping its material. Vertex data is per vertex [V]; faces index vertices [F].
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "skelmo/asset/transform.h"

namespace skelmo {

struct Material {
  std::string name;
  Eigen::Vector4f base_color = Eigen::Vector4f::Ones();  // RGBA factor, the fallback colour
  cv::Mat texture;  // base colour image, CV_8UC3 RGB (not BGR; alpha dropped), or empty
  bool has_texture() const { return !texture.empty(); }
};

struct SkinnedMesh {
  std::vector<Eigen::Vector3f> vertices;  // [V] rest pose, in the asset's (normalized) space
  std::vector<Eigen::Vector3i> faces;     // [F] counter-clockwise triangles
  std::vector<int> face_materials;        // [F] index into materials
  std::vector<Material> materials;        // at least one
  std::vector<Eigen::Vector3f> normals;   // [V] rest pose, or empty
  std::vector<Eigen::Vector2f> uvs;       // [V] TEXCOORD_0 (glTF: origin top-left), or empty
  std::vector<Eigen::Vector4f> colors;    // [V] vertex colours RGBA, or empty

  // Skin influences, any number per vertex, weights summing to 1 per vertex (CSR layout):
  // vertex v's influences are [influence_offsets[v], influence_offsets[v + 1]).
  std::vector<int> influence_offsets;    // [V + 1]
  std::vector<int> influence_joints;     // [I]
  std::vector<float> influence_weights;  // [I]

  // Skinning as glTF defines it: v(frame) = sum_k w_k * G_k(frame) * inverse_bind[k] * bind_v,
  // with G the joints' global transforms. The rest `vertices` are this with the rest pose.
  std::vector<Eigen::Vector3f> bind_vertices;  // [V]
  std::vector<Eigen::Vector3f> bind_normals;   // [V], or empty
  std::vector<Eigen::Matrix4f> inverse_bind;   // [J]

  int num_vertices() const { return static_cast<int>(vertices.size()); }
  int max_influences() const;
  // Adds one vertex's influences, dropping zero weights and normalizing the rest.
  void add_influences(const std::vector<std::pair<int, float>>& joint_weights);
  // Makes the rest pose the bind pose: bind_vertices = vertices, inverse_bind = rest_global^-1
  // (for meshes built in code).
  void bind_to_rest(const std::vector<Eigen::Matrix4f>& rest_global);
};

}  // namespace skelmo
