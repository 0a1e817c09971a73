#pragma once
// Internal to skelmo/asset: the glTF model built from an Assimp scene (assimp_import.cpp), in
// parts: materials and textures (assimp_material.cpp), nodes, meshes and the skin
// (assimp_mesh.cpp), animations (assimp_animation.cpp).
#include <assimp/scene.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "skelmo/asset/gltf_source.h"

namespace skelmo::assimp {

inline Eigen::Matrix4f to_eigen(const aiMatrix4x4& m) {
  Eigen::Matrix4f e;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) e(r, c) = m[r][c];
  return e;
}

inline std::vector<double> column_major(const Eigen::Matrix4f& m) {
  return std::vector<double>(m.data(), m.data() + 16);
}
// What the model is built from: the scene, the file, and the glTF indices given so far.
struct Builder {
  const aiScene& scene;
  std::string path;
  std::filesystem::path folder;
  tinygltf::Model& model;
  ModelWriter w;
  std::map<std::string, int> node_of_name;  // the first node of each name, breadth first
  std::map<int, int> skin_joint_of_node;    // node -> index in the skin
  std::vector<Eigen::Matrix4f> offsets;     // [skin joints] the first offset matrix of each
  std::vector<int> gltf_mesh;               // [aiMeshes] glTF mesh, -1 not built yet, -2 none
};

// One glTF material per Assimp material (assimp_material.cpp).
void add_materials(Builder& b);
// The node tree, breadth first from the scene's root (node 0) (assimp_mesh.cpp).
void add_nodes(Builder& b);
// The meshes under their nodes and the one skin over every bone (assimp_mesh.cpp).
void add_meshes(Builder& b);
// Every animation's node channels (assimp_animation.cpp).
void add_animations(Builder& b);

}  // namespace skelmo::assimp
