#include "skelmo/asset/gltf_import.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "skelmo/asset/gltf_source.h"
#include "skelmo/core/config.h"
#include "skelmo/core/error.h"
#include "skelmo/core/limits.h"
#include "skelmo/core/log.h"

namespace skelmo {
namespace {

std::string first_line(const std::string& text) {
  std::string line = text.substr(0, text.find('\n'));
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
  return line;
}

// tinygltf decodes images with stb by default; we keep the encoded bytes instead (export writes
// them back unchanged) and decode base colour textures with OpenCV. The user data is the model
// being read: tinygltf 2.7 hands over an image's buffer view without checking that the view lies
// inside its buffer (a fuzzed GLB read past it: tests/fuzz/regressions/gltf), so we check here.
bool keep_image_bytes(tinygltf::Image* image, const int index, std::string* err, std::string*, int,
                      int, const unsigned char* bytes, int size, void* user_data) {
  const auto& model = *static_cast<const tinygltf::Model*>(user_data);
  bool inside = size >= 0;
  if (image->bufferView >= 0) {  // tinygltf checked the view's and its buffer's index
    const tinygltf::BufferView& view = model.bufferViews[size_t(image->bufferView)];
    const size_t buffer = model.buffers[size_t(view.buffer)].data.size();
    inside = inside && view.byteOffset <= buffer && view.byteLength <= buffer - view.byteOffset &&
             size_t(size) == view.byteLength;
  }
  if (!inside) {
    if (err)
      *err += "image " + std::to_string(index) + ": bufferView " +
              std::to_string(image->bufferView) + " lies outside its buffer";
    return false;
  }
  image->image.assign(bytes, bytes + size);
  image->as_is = true;
  return true;
}

// The files a .gltf may read (its buffers' and images' uris): tinygltf's callbacks, confined to
// the asset's own folder. tinygltf's defaults would read any path a shared asset names (`..`,
// percent-encoded or absolute) into the model, and so into what `skelmo sample` writes; they
// would block on a FIFO; and they pass the path through wordexp(3) (`~`, `$VAR`). The callbacks'
// user data is a ReadScope: the asset's canonical folder, and the first refusal (tinygltf only
// warns when an image cannot be read, as for a missing texture; a refused one is an error).

struct ReadScope {
  std::filesystem::path folder;
  std::string refused;  // "<path>: <why>" of the first file refused
};

bool referenced_file_exists(const std::string& path, void*) {
  std::error_code ec;
  return std::filesystem::exists(path, ec);
}

std::string unexpanded(const std::string& path, void*) {
  return path;
}

bool read_referenced_file(std::vector<unsigned char>* out, std::string* err,
                          const std::string& path, void* user) {
  namespace fs = std::filesystem;
  ReadScope& scope = *static_cast<ReadScope*>(user);
  const std::string problem = confinement_problem(scope.folder, path);
  if (!problem.empty()) {
    *err = problem;
    if (scope.refused.empty()) scope.refused = path + ": " + problem;
    return false;
  }
  std::error_code ec;
  const fs::path file = fs::weakly_canonical(path, ec);
  const uintmax_t size = fs::file_size(file, ec);
  if (ec) {
    *err = "cannot read its size";
    return false;
  }
  std::ifstream in(file, std::ios::binary);
  out->resize(size_t(size));
  if (!in.read(reinterpret_cast<char*>(out->data()), std::streamsize(size))) {
    *err = "cannot read it";
    return false;
  }
  return true;
}

bool no_writes(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  *err = "the importer writes no files";
  return false;
}

// Refuses JSON nested deeper than run.limits.json_depth before tinygltf parses it (a deep enough
// nesting overflows its recursive conversion of extras: SIGSEGV). [begin, end) is the JSON text.
void check_json_depth(const unsigned char* begin, const unsigned char* end,
                      const std::string& path) {
  const int64_t max_depth = limits().json_depth;  // tinygltf recurses per level
  int64_t depth = 0;
  bool in_string = false, escaped = false;
  for (const unsigned char* c = begin; c < end; ++c) {
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (*c == '\\')
        escaped = true;
      else if (*c == '"')
        in_string = false;
    } else if (*c == '"') {
      in_string = true;
    } else if (*c == '{' || *c == '[') {
      if (++depth > max_depth)
        throw InputError(path + ": JSON nested deeper than the run.limits.json_depth limit of " +
                         std::to_string(max_depth) + " levels (at byte " +
                         std::to_string(c - begin) + ")");
    } else if (*c == '}' || *c == ']') {
      --depth;
    }
  }
}

void load_model(const std::string& path, tinygltf::Model& model) {
  const std::vector<unsigned char> bytes = read_asset_bytes(path);
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keep_image_bytes, &model);
  std::string err, warn;
  const std::string dir = std::filesystem::path(path).parent_path().string();
  ReadScope scope{asset_folder(path), ""};
  loader.SetFsCallbacks(
      {referenced_file_exists, unexpanded, read_referenced_file, no_writes, &scope});
  const bool binary = bytes.size() >= 4 && std::equal(bytes.begin(), bytes.begin() + 4, "glTF");
  if (binary) {  // the JSON chunk: its length at byte 12, its text from byte 20
    uint32_t length = 0;
    if (bytes.size() >= 20) std::memcpy(&length, bytes.data() + 12, 4);
    check_json_depth(bytes.data() + std::min<size_t>(20, bytes.size()),
                     bytes.data() + std::min<size_t>(bytes.size(), size_t(20) + length), path);
  } else {
    check_json_depth(bytes.data(), bytes.data() + bytes.size(), path);
  }
  bool ok;
  if (binary) {
    ok = loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(),
                                     static_cast<unsigned>(bytes.size()), dir);
  } else {
    ok =
        loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes.data()),
                                   static_cast<unsigned>(bytes.size()), dir);
  }
  if (!ok) {
    throw InputError(path + ": cannot read " + (binary ? "GLB" : "glTF JSON") + ": " +
                     (err.empty() ? "unknown error" : first_line(err)));
  }
  if (!scope.refused.empty())  // an image's uri (a buffer's fails the load above)
    throw InputError(path + ": reads " + scope.refused);
  if (!warn.empty()) log::get("asset")->warn("{}: {}", path, first_line(warn));
  // glTF 2.x only: another major version is another format (the spec says to refuse it).
  const std::string& version = model.asset.version;
  if (version.rfind("2.", 0) != 0)
    throw InputError(path + ": asset.version is '" + version + "'; SkelMo reads glTF 2.x");
}

// Parents, traversal order and rest transforms of every node; rejects nodes listed twice and
// cycles (naming the skin joint involved, if any).
void check_nodes(GltfSource& s) {
  const auto& model = s.model;
  const int N = int(model.nodes.size());
  s.node_parent.assign(N, -1);
  for (int n = 0; n < N; ++n) {
    for (int c : model.nodes[n].children) {
      if (c < 0 || c >= N)
        throw InputError(s.file + ": node " + std::to_string(n) + ": child " + std::to_string(c) +
                         " out of range (" + std::to_string(N) + " nodes)");
      if (s.node_parent[c] >= 0 || c == n)
        throw InputError(s.file + ": node " + std::to_string(c) + " is used twice (child of node " +
                         std::to_string(c == n ? n : s.node_parent[c]) + " and node " +
                         std::to_string(n) + ")");
      s.node_parent[c] = n;
    }
  }
  // Every node below a root, breadth first; a node left out hangs from a cycle (each node has
  // one parent at most), found by walking up N + 1 parents from it. Linear in the nodes.
  s.node_order.clear();
  for (int n = 0; n < N; ++n)
    if (s.node_parent[n] < 0) s.node_order.push_back(n);
  for (size_t i = 0; i < s.node_order.size(); ++i)
    for (int c : model.nodes[s.node_order[i]].children) s.node_order.push_back(c);
  if (int(s.node_order.size()) < N) {
    std::vector<char> reached(size_t(N), 0);
    for (int n : s.node_order) reached[size_t(n)] = 1;
    const int n = int(std::find(reached.begin(), reached.end(), 0) - reached.begin());
    int p = n;
    for (int steps = 0; steps <= N; ++steps) p = s.node_parent[p];
    std::string where = s.file + ": node " + std::to_string(n);
    for (size_t k = 0; k < model.skins.size(); ++k) {
      const auto& joints = model.skins[k].joints;
      const auto it = std::find(joints.begin(), joints.end(), n);
      if (it != joints.end())
        where = s.file + ": skin " + std::to_string(k) + " joint " +
                std::to_string(it - joints.begin());
    }
    throw InputError(where + ": parent cycle through node " + std::to_string(p));
  }
  for (size_t k = 0; k < model.scenes.size(); ++k)
    for (int n : model.scenes[k].nodes)
      if (n < 0 || n >= N)
        throw InputError(s.file + ": scene " + std::to_string(k) + ": node " + std::to_string(n) +
                         " out of range (" + std::to_string(N) + " nodes)");
  s.node_rest.clear();
  for (int n = 0; n < N; ++n) {
    const auto& node = model.nodes[n];
    const std::string where = s.file + ": node " + std::to_string(n);
    if (node.mesh >= int(model.meshes.size()))
      throw InputError(where + ": mesh " + std::to_string(node.mesh) + " out of range (" +
                       std::to_string(model.meshes.size()) + " meshes)");
    if (node.skin >= int(model.skins.size()))
      throw InputError(where + ": skin " + std::to_string(node.skin) + " out of range (" +
                       std::to_string(model.skins.size()) + " skins)");
    s.node_rest.push_back(node_transform(node, where));
  }
}

void check_skins(const GltfSource& s) {
  const auto& model = s.model;
  for (size_t k = 0; k < model.skins.size(); ++k) {
    const auto& skin = model.skins[k];
    const std::string where = s.file + ": skin " + std::to_string(k);
    if (skin.joints.empty()) throw InputError(where + ": no joints");
    std::set<int> seen;
    for (size_t j = 0; j < skin.joints.size(); ++j) {
      const int n = skin.joints[j];
      if (n < 0 || n >= int(model.nodes.size()))
        throw InputError(where + " joint " + std::to_string(j) + ": node " + std::to_string(n) +
                         " out of range (" + std::to_string(model.nodes.size()) + " nodes)");
      if (!seen.insert(n).second)
        throw InputError(where + " joint " + std::to_string(j) + ": node " + std::to_string(n) +
                         " is listed twice");
    }
    if (skin.inverseBindMatrices >= 0) {
      const int count =
          accessor_count(model, skin.inverseBindMatrices, where + " inverseBindMatrices");
      if (count < int(skin.joints.size()))
        throw InputError(where + " inverseBindMatrices: " + std::to_string(count) +
                         " matrices for " + std::to_string(skin.joints.size()) + " joints");
    }
  }
}

// The skin behind the most mesh vertices (ties: the most joints, then the first).
int choose_skin(const GltfSource& s) {
  const auto& model = s.model;
  std::vector<std::pair<long, long>> score(model.skins.size(), {0, 0});
  for (size_t k = 0; k < model.skins.size(); ++k)
    score[k].second = long(model.skins[k].joints.size());
  for (const auto& node : model.nodes) {
    if (node.skin < 0 || node.mesh < 0) continue;
    for (const auto& prim : model.meshes[node.mesh].primitives) {
      const auto it = prim.attributes.find("POSITION");
      if (it != prim.attributes.end() && it->second >= 0 &&
          it->second < int(model.accessors.size()))
        score[node.skin].first += long(model.accessors[it->second].count);
    }
  }
  return int(std::max_element(score.begin(), score.end()) - score.begin());
}

void check_extensions(const tinygltf::Model& model, const std::string& path) {
  for (const auto& ext : model.extensionsRequired)
    if (ext == "KHR_draco_mesh_compression" || ext == "EXT_meshopt_compression" ||
        ext == "KHR_texture_basisu")
      throw InputError(path + ": requires extension " + ext +
                       ", which SkelMo does not decode (re-export the asset without it)");
}

// The chosen skin's joint tree: each skin joint's nearest joint ancestor (non-joint nodes
// between collapse), and the node at its root.
struct JointTree {
  std::vector<int> skin_joint_of_node;  // [nodes] index in skin.joints, -1 for other nodes
  std::vector<int> up;                  // [skin joints] ancestor joint node, -1 for tree roots
  int root_node = -1;  // the one tree root, the nearest node above all, or -1: an added origin
};

JointTree joint_tree(const GltfSource& s) {
  const auto& skin = s.model.skins[s.skin];
  JointTree tree;
  tree.skin_joint_of_node.assign(s.model.nodes.size(), -1);
  for (size_t k = 0; k < skin.joints.size(); ++k) tree.skin_joint_of_node[skin.joints[k]] = int(k);
  tree.up.assign(skin.joints.size(), -1);
  std::vector<int> roots;
  for (size_t k = 0; k < skin.joints.size(); ++k) {
    int p = s.node_parent[skin.joints[k]];
    while (p >= 0 && tree.skin_joint_of_node[p] < 0) p = s.node_parent[p];
    tree.up[k] = p;
    if (p < 0) roots.push_back(skin.joints[k]);
  }
  int& root_node = tree.root_node;
  root_node = roots.size() == 1 ? roots[0] : -1;
  if (roots.size() > 1) {
    // The nearest node above every tree root, if they share one.
    for (int a = s.node_parent[roots[0]]; a >= 0 && root_node < 0; a = s.node_parent[a]) {
      bool above_all = true;
      for (int r : roots) {
        int p = r;
        while (p >= 0 && p != a) p = s.node_parent[p];
        above_all = above_all && p == a;
      }
      if (above_all) root_node = a;
    }
  }
  return tree;
}

// The skeleton's joints (names, parents) and asset.joint_nodes, depth-first from the root with
// children in skin order: parents before children. Returns each node's joint [nodes] (-1: none).
std::vector<int> add_joints(const GltfSource& s, const JointTree& tree, Asset& asset) {
  const auto& model = s.model;
  const auto& skin = model.skins[s.skin];
  const int root_node = tree.root_node;
  std::map<int, std::vector<int>> kids;  // node (-1: the added origin root) -> joint nodes
  for (size_t k = 0; k < skin.joints.size(); ++k)
    if (skin.joints[k] != root_node)
      kids[tree.up[k] < 0 ? root_node : tree.up[k]].push_back(skin.joints[k]);
  Skeleton& sk = asset.skeleton;
  std::vector<int> stack{root_node}, stack_parent{-1};
  std::vector<int> joint_of_node(model.nodes.size(), -1);
  while (!stack.empty()) {
    const int n = stack.back(), parent = stack_parent.back();
    stack.pop_back();
    stack_parent.pop_back();
    const int j = sk.num_joints();
    if (n >= 0) joint_of_node[n] = j;
    asset.joint_nodes.push_back(n);
    sk.parents.push_back(parent);
    std::string name = n < 0 ? "root" : model.nodes[n].name;
    if (name.empty()) name = "node_" + std::to_string(n);
    if (std::find(sk.names.begin(), sk.names.end(), name) != sk.names.end())
      name += "_" + std::to_string(j);
    sk.names.push_back(name);
    const auto& c = kids[n];
    for (auto it = c.rbegin(); it != c.rend(); ++it) {
      stack.push_back(*it);
      stack_parent.push_back(j);
    }
  }
  return joint_of_node;
}

// Rest pose in the asset's space, every node transform applied: the joints' rest globals [J]
// from the nodes' [nodes]; sets the skeleton's rest locals.
std::vector<Eigen::Matrix4f> rest_pose(const std::vector<Eigen::Matrix4f>& node_global,
                                       Asset& asset) {
  Skeleton& sk = asset.skeleton;
  const int J = sk.num_joints();
  std::vector<Eigen::Matrix4f> rest_global(J);
  for (int j = 0; j < J; ++j) {
    const int n = asset.joint_nodes[j];
    rest_global[j] = n < 0 ? Eigen::Matrix4f::Identity() : node_global[n];
    const int p = sk.parents[j];
    const Eigen::Matrix4f local =
        p < 0 ? rest_global[j] : Eigen::Matrix4f(rest_global[p].inverse() * rest_global[j]);
    sk.rest_local.push_back(Transform::from_matrix(local));
  }
  return rest_global;
}

// Inverse bind matrices per joint [J]; joints outside the skin are bound at rest.
std::vector<Eigen::Matrix4f> inverse_binds(const GltfSource& s, const JointTree& tree,
                                           const std::vector<int>& joint_nodes,
                                           const std::vector<Eigen::Matrix4f>& rest_global,
                                           const std::string& skin_where) {
  const auto& skin = s.model.skins[s.skin];
  const int J = int(joint_nodes.size());
  std::vector<Eigen::Matrix4f> inverse_bind(J);
  std::vector<float> ibm;
  if (skin.inverseBindMatrices >= 0)
    ibm = read_floats(s.model, skin.inverseBindMatrices, TINYGLTF_TYPE_MAT4,
                      skin_where + " inverseBindMatrices");
  for (int j = 0; j < J; ++j) {
    const int n = joint_nodes[j];
    const int k = n < 0 ? -1 : tree.skin_joint_of_node[n];
    if (k < 0)
      inverse_bind[j] = rest_global[j].inverse();
    else if (ibm.empty())
      inverse_bind[j] = Eigen::Matrix4f::Identity();
    else
      inverse_bind[j] = Eigen::Map<const Eigen::Matrix4f>(&ibm[size_t(k) * 16]);
  }
  return inverse_bind;
}

}  // namespace

ImportOptions import_options(const DataConfig& data) {
  ImportOptions o;
  o.max_joints = int(data.max_joints);
  o.max_vertices = int(data.max_vertices);
  o.fps = float(data.fps);
  return o;
}

Asset import_gltf(const std::string& path, const ImportOptions& options) {
  tinygltf::Model model;
  load_model(path, model);
  return import_model(path, std::move(model), options);
}

Asset import_model(const std::string& path, tinygltf::Model parsed, const ImportOptions& options) {
  auto source = std::make_shared<GltfSource>();
  GltfSource& s = *source;
  s.file = path;
  s.model = std::move(parsed);
  const auto& model = s.model;
  check_extensions(model, path);
  check_nodes(s);
  if (model.skins.empty())
    throw InputError(
        path + ": no skin" +
        (model.animations.empty() ? std::string() : " (a plain node animation is not a rig)") +
        ": SkelMo needs a mesh skinned to joints");
  check_skins(s);
  s.skin = choose_skin(s);
  const std::string skin_where = path + ": skin " + std::to_string(s.skin);

  const JointTree tree = joint_tree(s);
  Asset asset;
  asset.path = path;
  Skeleton& sk = asset.skeleton;
  const std::vector<int> joint_of_node = add_joints(s, tree, asset);
  const int J = sk.num_joints();
  if (J > options.max_joints)
    throw InputError(skin_where + ": " + std::to_string(J) +
                     " joints, more than data.max_joints = " + std::to_string(options.max_joints));
  const auto node_global = s.node_globals(s.node_rest);
  const auto rest_global = rest_pose(node_global, asset);
  SkinnedMesh& mesh = asset.mesh;
  mesh.inverse_bind = inverse_binds(s, tree, asset.joint_nodes, rest_global, skin_where);

  // Geometry: every mesh node of the scene, merged (gltf_mesh.cpp).
  merge_meshes(s, joint_of_node, rest_global, node_global, options.max_vertices, mesh);

  // Normalization (paper Sec. 3).
  asset.normalization = compute_normalization(mesh.vertices, options.yaw_degrees);
  if (!options.normalize) {
    asset.normalization.scale = 1;
    asset.normalization.translation.setZero();
  }
  apply_normalization(asset.normalization, sk, mesh);
  sk.check(skin_where);

  parse_animations(s, asset.clips);
  asset.source = source;
  return asset;
}

}  // namespace skelmo
