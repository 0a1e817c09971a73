#include "skelmo/asset/assimp_import.h"

#include <assimp/DefaultIOSystem.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "skelmo/asset/assimp_scene.h"
#include "skelmo/asset/gltf_source.h"
#include "skelmo/core/error.h"

namespace skelmo {
namespace {

namespace fs = std::filesystem;

// Post-processing: only steps that leave the node tree, the bones and the animation keys as the
// file has them (no PreTransformVertices, OptimizeGraph, Debone, MakeLeftHanded or global scale).
// Triangulate: SkelMo's meshes are triangles (points and lines are then skipped). Join identical
// vertices: FBX and COLLADA store one vertex per face corner; joined, the count checked against
// data.max_vertices is the mesh's. FlipUVs: Assimp's UV origin is bottom-left, glTF's top-left.
// Validate: Assimp's own checks (weights, indices in range) before we read anything. Influences
// are not limited: SkelMo keeps every weight (JOINTS_n / WEIGHTS_n in sets of four).
constexpr unsigned kFlags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                            aiProcess_FlipUVs | aiProcess_ValidateDataStructure;

std::string first_line(const std::string& text) {
  std::string line = text.substr(0, text.find('\n'));
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
  return line;
}

// The files Assimp opens (the asset, and what it refers to: an OBJ's .mtl, an MD5's anims) obey
// the rule glTF uris follow: inside the asset's folder, regular files, nothing written.
class ConfinedIOSystem : public Assimp::DefaultIOSystem {
 public:
  explicit ConfinedIOSystem(fs::path folder) : folder_(std::move(folder)) {}
  bool Exists(const char* file) const override {
    return confinement_problem(folder_, file).empty();
  }
  Assimp::IOStream* Open(const char* file, const char* mode = "rb") override {
    if (std::strpbrk(mode, "wa+")) {
      refused_ = std::string(file) + ": the importer writes no files";
      return nullptr;
    }
    const std::string problem = confinement_problem(folder_, file);
    if (!problem.empty()) {
      refused_ = std::string(file) + ": " + problem;
      return nullptr;
    }
    return DefaultIOSystem::Open(file, mode);
  }
  const std::string& refused() const { return refused_; }

 private:
  fs::path folder_;
  std::string refused_;
};

using assimp::Builder;

tinygltf::Model build_model(const std::string& path, const fs::path& folder, const aiScene& scene) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "SkelMo (Assimp import)";
  model.buffers.resize(1);
  Builder b{scene, path, folder, model, ModelWriter{model, model.buffers[0].data}, {}, {}, {}, {}};
  // A file without bones gets no materials: its error is "no skin", not a texture's.
  bool skinned = false;
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) skinned = skinned || scene.mMeshes[m]->HasBones();
  if (skinned) assimp::add_materials(b);
  assimp::add_nodes(b);
  assimp::add_meshes(b);
  assimp::add_animations(b);
  tinygltf::Scene s;
  s.nodes = {0};
  model.scenes.push_back(s);
  model.defaultScene = 0;
  return model;
}

std::vector<std::string> extensions() {
  std::string list;
  Assimp::Importer().GetExtensionList(list);  // "*.3d;*.3ds;..."
  std::vector<std::string> out;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ';');) {
    if (item.rfind("*.", 0) == 0) item = item.substr(2);
    std::transform(item.begin(), item.end(), item.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    // SkelMo reads glTF itself (import_gltf).
    if (!item.empty() && item != "gltf" && item != "glb") out.push_back(item);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace

bool assimp_reads(const std::string& extension) {
  static const std::vector<std::string> known = extensions();
  std::string ext = extension.rfind('.', 0) == 0 ? extension.substr(1) : extension;
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return std::binary_search(known.begin(), known.end(), ext);
}

std::string assimp_extensions() {
  std::string out;
  for (const auto& e : extensions()) out += (out.empty() ? "" : " ") + e;
  return out;
}

Asset import_assimp(const std::string& path, const ImportOptions& options) {
  check_asset_file(path);  // regular, non-empty, within run.limits.file_bytes
  const fs::path folder = asset_folder(path);
  Assimp::Importer importer;
  auto* io = new ConfinedIOSystem(folder);
  importer.SetIOHandler(io);  // the importer owns and deletes it
  // Pivots baked into each node's transform: kept, they become extra "$AssimpFbx$" nodes whose
  // animation the glTF path would collapse away with the nodes between joints.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
  const aiScene* scene = importer.ReadFile(path, kFlags);
  if (!scene || !scene->mRootNode) {
    std::string why = first_line(importer.GetErrorString());
    if (!io->refused().empty()) why += (why.empty() ? "" : "; ") + io->refused();
    throw InputError(path + ": Assimp cannot read it: " + (why.empty() ? "unknown error" : why));
  }
  return import_model(path, build_model(path, folder, *scene), options);
}

}  // namespace skelmo
