#include "skelmo/asset/assimp_import.h"

#include <assimp/DefaultIOSystem.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "skelmo/asset/gltf_source.h"
#include "skelmo/core/error.h"
#include "skelmo/core/log.h"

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

// Ticks per second when a file gives none (mTicksPerSecond == 0, "not specified" in anim.h): 25,
// the rate Assimp's viewer and the usual Assimp animation players assume.
constexpr double kDefaultTicksPerSecond = 25;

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

Eigen::Matrix4f to_eigen(const aiMatrix4x4& m) {
  Eigen::Matrix4f e;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) e(r, c) = m[r][c];
  return e;
}

std::vector<double> column_major(const Eigen::Matrix4f& m) {
  return std::vector<double>(m.data(), m.data() + 16);
}

// What the model is built from: the scene, the file, and the glTF indices given so far.
struct Builder {
  const aiScene& scene;
  std::string path;
  fs::path folder;
  tinygltf::Model& model;
  ModelWriter w;
  std::map<std::string, int> node_of_name;  // the first node of each name, breadth first
  std::map<int, int> skin_joint_of_node;    // node -> index in the skin
  std::vector<Eigen::Matrix4f> offsets;     // [skin joints] the first offset matrix of each
  std::vector<int> gltf_mesh;               // [aiMeshes] glTF mesh, -1 not built yet, -2 none
};

// The image bytes of a material's texture path: embedded ("*N" or by name), or a file next to
// the asset. Empty (with a warning) when it is missing or not an image OpenCV decodes.
std::vector<unsigned char> texture_bytes(Builder& b, const std::string& texture,
                                         const std::string& where) {
  std::vector<unsigned char> bytes;
  if (const aiTexture* t = b.scene.GetEmbeddedTexture(texture.c_str())) {
    if (t->mHeight == 0) {
      const auto* p = reinterpret_cast<const unsigned char*>(t->pcData);
      bytes.assign(p, p + t->mWidth);
    } else {  // uncompressed aiTexel rows: b, g, r, a, as OpenCV's BGRA
      cv::Mat bgra(int(t->mHeight), int(t->mWidth), CV_8UC4, t->pcData);
      cv::imencode(".png", bgra, bytes);
    }
  } else {
    std::string name = texture;
    std::replace(name.begin(), name.end(), '\\', '/');
    const bool absolute = fs::path(name).is_absolute() ||
                          (name.size() > 1 && name[1] == ':' && std::isalpha(name[0]));
    fs::path file = fs::path(b.path).parent_path() / name;
    // Authoring tools write absolute paths of the machine the asset was made on: the file is then
    // looked for by its name in the asset's folder.
    if (absolute && !confinement_problem(b.folder, name).empty()) {
      file = b.folder / fs::path(name).filename();
      log::get("asset")->warn("{}: texture '{}' is an absolute path: reading {} instead", where,
                              texture, file.string());
    }
    std::error_code ec;
    if (!fs::exists(file, ec)) {
      log::get("asset")->warn("{}: texture '{}' not found: using the base colour only", where,
                              file.string());
      return {};
    }
    const std::string problem = confinement_problem(b.folder, file.string());
    if (!problem.empty()) throw InputError(where + ": texture '" + texture + "': " + problem);
    bytes = read_asset_bytes(file.string());
  }
  const cv::Mat decoded = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  if (decoded.empty()) {
    log::get("asset")->warn("{}: texture '{}' is not an image SkelMo decodes: base colour only",
                            where, texture);
    return {};
  }
  const bool png = bytes.size() > 3 && bytes[0] == 0x89 && bytes[1] == 'P';
  const bool jpeg = bytes.size() > 2 && bytes[0] == 0xFF && bytes[1] == 0xD8;
  if (!png && !jpeg) cv::imencode(".png", decoded, bytes);  // glTF images are PNG or JPEG
  return bytes;
}

// One glTF material per Assimp material: the base colour and its texture (embedded in the model
// as glTF.image bytes, as the glTF loader keeps them).
void add_materials(Builder& b) {
  for (unsigned m = 0; m < b.scene.mNumMaterials; ++m) {
    const aiMaterial& source = *b.scene.mMaterials[m];
    const std::string where = b.path + ": material " + std::to_string(m);
    tinygltf::Material material;
    material.name = source.GetName().C_Str();
    aiColor4D color(1, 1, 1, 1);
    if (source.Get(AI_MATKEY_BASE_COLOR, color) != AI_SUCCESS)
      source.Get(AI_MATKEY_COLOR_DIFFUSE, color);
    material.pbrMetallicRoughness.baseColorFactor = {color.r, color.g, color.b, color.a};
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 1.0;
    aiString texture;
    if (source.GetTexture(aiTextureType_BASE_COLOR, 0, &texture) == AI_SUCCESS ||
        source.GetTexture(aiTextureType_DIFFUSE, 0, &texture) == AI_SUCCESS) {
      std::vector<unsigned char> bytes = texture_bytes(b, texture.C_Str(), where);
      if (!bytes.empty()) {
        tinygltf::Image image;
        image.name = texture.C_Str();
        image.image = std::move(bytes);
        image.as_is = true;
        b.model.images.push_back(image);
        tinygltf::Texture t;
        t.source = int(b.model.images.size()) - 1;
        b.model.textures.push_back(t);
        material.pbrMetallicRoughness.baseColorTexture.index = int(b.model.textures.size()) - 1;
      }
    }
    b.model.materials.push_back(material);
  }
}

// The node tree, breadth first from the scene's root (node 0), each with its local matrix.
void add_nodes(Builder& b) {
  std::vector<std::pair<const aiNode*, int>> queue{{b.scene.mRootNode, -1}};
  for (size_t i = 0; i < queue.size(); ++i) {
    const auto [source, parent] = queue[i];
    tinygltf::Node node;
    node.name = source->mName.C_Str();
    node.matrix = column_major(to_eigen(source->mTransformation));
    b.model.nodes.push_back(node);
    const int n = int(b.model.nodes.size()) - 1;
    b.node_of_name.emplace(node.name, n);
    if (parent >= 0) b.model.nodes[parent].children.push_back(n);
    for (unsigned c = 0; c < source->mNumChildren; ++c) queue.push_back({source->mChildren[c], n});
  }
}

// Each vertex's (skin joint, weight) pairs [V]; adds the mesh's bones to the skin. `to_skin` maps
// the mesh's positions into the space of the skin's inverse bind matrices (the first mesh to
// use a bone sets its matrix; another mesh's offsets differ by its own bind transform).
std::vector<std::vector<std::pair<int, float>>> mesh_weights(Builder& b, const aiMesh& m,
                                                             const std::string& where,
                                                             Eigen::Matrix4f& to_skin) {
  std::vector<std::vector<std::pair<int, float>>> weights(m.mNumVertices);
  to_skin.setIdentity();
  for (unsigned k = 0; k < m.mNumBones; ++k) {
    const aiBone& bone = *m.mBones[k];
    const auto it = b.node_of_name.find(bone.mName.C_Str());
    if (it == b.node_of_name.end())
      throw InputError(where + " bone " + std::to_string(k) + " '" + bone.mName.C_Str() +
                       "': no node of that name");
    const Eigen::Matrix4f offset = to_eigen(bone.mOffsetMatrix);
    auto [joint, added] = b.skin_joint_of_node.emplace(it->second, int(b.offsets.size()));
    if (added) b.offsets.push_back(offset);
    if (k == 0) to_skin = b.offsets[joint->second].inverse() * offset;
    for (unsigned i = 0; i < bone.mNumWeights; ++i) {
      const aiVertexWeight& vw = bone.mWeights[i];
      if (vw.mVertexId >= m.mNumVertices || !std::isfinite(vw.mWeight) || vw.mWeight < 0)
        throw InputError(where + " bone " + std::to_string(k) + " weight " + std::to_string(i) +
                         ": vertex " + std::to_string(vw.mVertexId) + " weight " +
                         std::to_string(vw.mWeight) + " (" + std::to_string(m.mNumVertices) +
                         " vertices, weights >= 0)");
      if (vw.mWeight > 0) weights[vw.mVertexId].push_back({joint->second, vw.mWeight});
    }
  }
  return weights;
}

// JOINTS_k / WEIGHTS_k for the influences [V], in sets of four, each vertex's weights summing
// to 1 as glTF requires (FBX weights need not; export writes these accessors as they are). A
// vertex without weight follows the skin's first joint.
void add_influences(Builder& b, std::vector<std::vector<std::pair<int, float>>> weights,
                    const std::string& where, tinygltf::Primitive& p) {
  size_t most = 1, unweighted = 0;
  for (auto& v : weights) {
    float sum = 0;
    for (const auto& jw : v) sum += jw.second;
    if (v.empty() || !(sum > 0)) {
      v = {{0, 1.0f}};
      ++unweighted;
    }
    for (auto& jw : v) jw.second /= sum > 0 ? sum : 1.0f;
    most = std::max(most, v.size());
  }
  if (unweighted)
    log::get("asset")->warn("{}: {} vertices have no weight: bound to skin joint 0", where,
                            unweighted);
  for (size_t k = 0; k * 4 < most; ++k) {
    std::vector<uint16_t> joints(weights.size() * 4, 0);
    std::vector<float> values(weights.size() * 4, 0.0f);
    for (size_t v = 0; v < weights.size(); ++v)
      for (size_t i = 4 * k, slot = 0; i < weights[v].size() && slot < 4; ++i, ++slot) {
        joints[v * 4 + slot] = uint16_t(weights[v][i].first);
        values[v * 4 + slot] = weights[v][i].second;
      }
    p.attributes["JOINTS_" + std::to_string(k)] = b.w.accessor(
        joints, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, 4, kArrayBuffer);
    p.attributes["WEIGHTS_" + std::to_string(k)] =
        b.w.accessor(values, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, 4, kArrayBuffer);
  }
}

// The glTF mesh of Assimp mesh `index` (one primitive), or -2 when it has no triangles.
int build_mesh(Builder& b, unsigned index) {
  if (b.gltf_mesh[index] != -1) return b.gltf_mesh[index];
  const aiMesh& m = *b.scene.mMeshes[index];
  const std::string where =
      b.path + ": mesh " + std::to_string(index) + " '" + m.mName.C_Str() + "'";
  std::vector<uint32_t> indices;
  for (unsigned f = 0; f < m.mNumFaces; ++f)
    if (m.mFaces[f].mNumIndices == 3)
      indices.insert(indices.end(), m.mFaces[f].mIndices, m.mFaces[f].mIndices + 3);
  if (indices.empty() || m.mNumVertices == 0) {
    log::get("asset")->warn("{}: no triangles: left out", where);
    return b.gltf_mesh[index] = -2;
  }
  Eigen::Matrix4f to_skin = Eigen::Matrix4f::Identity();
  const auto weights = m.HasBones() ? mesh_weights(b, m, where, to_skin)
                                    : std::vector<std::vector<std::pair<int, float>>>{};
  const Eigen::Matrix3f normal_map = to_skin.topLeftCorner<3, 3>().inverse().transpose();
  std::vector<float> positions, normals, uvs, colors;
  for (unsigned v = 0; v < m.mNumVertices; ++v) {
    const aiVector3D& x = m.mVertices[v];
    const Eigen::Vector3f p = (to_skin * Eigen::Vector4f(x.x, x.y, x.z, 1)).head<3>();
    positions.insert(positions.end(), {p.x(), p.y(), p.z()});
    if (m.HasNormals()) {
      Eigen::Vector3f n =
          normal_map * Eigen::Vector3f(m.mNormals[v].x, m.mNormals[v].y, m.mNormals[v].z);
      n = n.norm() > 1e-12f ? Eigen::Vector3f(n.normalized()) : Eigen::Vector3f::UnitY();
      normals.insert(normals.end(), {n.x(), n.y(), n.z()});
    }
    if (m.HasTextureCoords(0))
      uvs.insert(uvs.end(), {m.mTextureCoords[0][v].x, m.mTextureCoords[0][v].y});
    if (m.HasVertexColors(0)) {
      const aiColor4D& c = m.mColors[0][v];
      colors.insert(colors.end(), {c.r, c.g, c.b, c.a});
    }
  }
  tinygltf::Primitive p;
  p.mode = TINYGLTF_MODE_TRIANGLES;
  p.attributes["POSITION"] = b.w.accessor(positions, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                          TINYGLTF_TYPE_VEC3, 3, kArrayBuffer, true);
  if (!normals.empty())
    p.attributes["NORMAL"] =
        b.w.accessor(normals, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 3, kArrayBuffer);
  if (!uvs.empty())
    p.attributes["TEXCOORD_0"] =
        b.w.accessor(uvs, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, 2, kArrayBuffer);
  if (!colors.empty())
    p.attributes["COLOR_0"] =
        b.w.accessor(colors, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, 4, kArrayBuffer);
  if (m.HasBones()) add_influences(b, weights, where, p);
  p.indices = b.w.accessor(indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, 1,
                           kElementArrayBuffer);
  if (m.mMaterialIndex < b.model.materials.size()) p.material = int(m.mMaterialIndex);
  tinygltf::Mesh mesh;
  mesh.name = m.mName.C_Str();
  mesh.primitives.push_back(p);
  b.model.meshes.push_back(mesh);
  return b.gltf_mesh[index] = int(b.model.meshes.size()) - 1;
}

// Each node's meshes as child nodes (identity transforms) carrying the mesh, skinned meshes with
// skin 0; then the skin, when any mesh has bones.
void add_meshes(Builder& b) {
  b.gltf_mesh.assign(b.scene.mNumMeshes, -1);
  std::vector<const aiNode*> nodes{b.scene.mRootNode};
  for (size_t i = 0; i < nodes.size(); ++i)
    for (unsigned c = 0; c < nodes[i]->mNumChildren; ++c) nodes.push_back(nodes[i]->mChildren[c]);
  for (size_t n = 0; n < nodes.size(); ++n)  // the same order as add_nodes: node n is nodes[n]
    for (unsigned k = 0; k < nodes[n]->mNumMeshes; ++k) {
      const unsigned index = nodes[n]->mMeshes[k];
      if (index >= b.scene.mNumMeshes) continue;  // ValidateDataStructure refuses these
      const int mesh = build_mesh(b, index);
      if (mesh < 0) continue;
      tinygltf::Node node;
      node.name = b.model.meshes[mesh].name;
      node.mesh = mesh;
      if (b.scene.mMeshes[index]->HasBones()) node.skin = 0;
      b.model.nodes.push_back(node);
      b.model.nodes[n].children.push_back(int(b.model.nodes.size()) - 1);
    }
  if (b.offsets.empty()) return;
  tinygltf::Skin skin;
  skin.joints.resize(b.offsets.size());
  for (const auto& [node, joint] : b.skin_joint_of_node) skin.joints[joint] = node;
  std::vector<float> ibm;
  for (const auto& m : b.offsets) ibm.insert(ibm.end(), m.data(), m.data() + 16);
  skin.inverseBindMatrices =
      b.w.accessor(ibm, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, 16, 0);
  b.model.skins.push_back(skin);
}

// One sampler and channel for a key track: times in seconds (keys at or before the previous
// key's time dropped, as glTF needs increasing times), values of `width` floats.
template <class Key, class Value>
void add_track(Builder& b, tinygltf::Animation& animation, int node, const char* path,
               const Key* keys, unsigned count, double ticks_per_second, Value value) {
  std::vector<float> times, values;
  for (unsigned k = 0; k < count; ++k) {
    const float t = float(keys[k].mTime / ticks_per_second);
    if (!times.empty() && !(t > times.back())) continue;
    times.push_back(t);
    value(keys[k], values);
  }
  if (times.empty()) return;
  tinygltf::AnimationSampler sampler;
  sampler.input =
      b.w.accessor(times, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, 1, 0, true);
  const bool rotation = std::strcmp(path, "rotation") == 0;
  sampler.output =
      b.w.accessor(values, TINYGLTF_COMPONENT_TYPE_FLOAT,
                   rotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3, rotation ? 4 : 3, 0);
  sampler.interpolation = "LINEAR";
  animation.samplers.push_back(sampler);
  tinygltf::AnimationChannel channel;
  channel.sampler = int(animation.samplers.size()) - 1;
  channel.target_node = node;
  channel.target_path = path;
  animation.channels.push_back(channel);
}

// Every animation's node channels (mesh morph channels are not skeleton motion: left out).
void add_animations(Builder& b) {
  auto vec3 = [](const aiVectorKey& k, std::vector<float>& out) {
    out.insert(out.end(), {k.mValue.x, k.mValue.y, k.mValue.z});
  };
  auto quat = [](const aiQuatKey& k, std::vector<float>& out) {
    aiQuaternion q = k.mValue;
    q.Normalize();
    out.insert(out.end(), {q.x, q.y, q.z, q.w});
  };
  for (unsigned a = 0; a < b.scene.mNumAnimations; ++a) {
    const aiAnimation& source = *b.scene.mAnimations[a];
    const double tps = source.mTicksPerSecond > 0 ? source.mTicksPerSecond : kDefaultTicksPerSecond;
    tinygltf::Animation animation;
    animation.name = source.mName.C_Str();
    for (unsigned c = 0; c < source.mNumChannels; ++c) {
      const aiNodeAnim& ch = *source.mChannels[c];
      const auto it = b.node_of_name.find(ch.mNodeName.C_Str());
      if (it == b.node_of_name.end()) {
        log::get("asset")->warn("{}: animation {} channel {}: no node '{}': left out", b.path, a, c,
                                ch.mNodeName.C_Str());
        continue;
      }
      add_track(b, animation, it->second, "translation", ch.mPositionKeys, ch.mNumPositionKeys, tps,
                vec3);
      add_track(b, animation, it->second, "rotation", ch.mRotationKeys, ch.mNumRotationKeys, tps,
                quat);
      add_track(b, animation, it->second, "scale", ch.mScalingKeys, ch.mNumScalingKeys, tps, vec3);
    }
    if (!animation.channels.empty()) b.model.animations.push_back(animation);
  }
}

tinygltf::Model build_model(const std::string& path, const fs::path& folder, const aiScene& scene) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "SkelMo (Assimp import)";
  model.buffers.resize(1);
  Builder b{scene, path, folder, model, ModelWriter{model, model.buffers[0].data}, {}, {}, {}, {}};
  // A file without bones gets no materials: its error is "no skin", not a texture's.
  bool skinned = false;
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) skinned = skinned || scene.mMeshes[m]->HasBones();
  if (skinned) add_materials(b);
  add_nodes(b);
  add_meshes(b);
  add_animations(b);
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
  check_asset_file(path);  // regular, non-empty, under the glTF path's 2 GiB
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
