#include "skelmo/asset/gltf_export.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <sstream>

#include "skelmo/asset/gltf_source.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"

namespace skelmo {
namespace {

void pad4(std::vector<unsigned char>& data) {
  while (data.size() % 4) data.push_back(0);
}

std::string mime_of(const std::vector<unsigned char>& bytes, const std::string& known) {
  if (!known.empty()) return known;
  if (bytes.size() > 3 && bytes[0] == 0x89 && bytes[1] == 'P') return "image/png";
  if (bytes.size() > 2 && bytes[0] == 0xFF && bytes[1] == 0xD8) return "image/jpeg";
  return "image/png";
}

// One buffer for the GLB's binary chunk: every buffer view copied in, images embedded.
void merge_buffers(tinygltf::Model& model) {
  std::vector<unsigned char> merged;
  for (auto& view : model.bufferViews) {
    if (view.buffer < 0 || view.buffer >= int(model.buffers.size()) ||
        view.byteLength > model.buffers[view.buffer].data.size() ||
        view.byteOffset > model.buffers[view.buffer].data.size() - view.byteLength)
      throw InputError("bufferView exceeds its buffer");
    const auto& src = model.buffers[view.buffer].data;
    pad4(merged);
    const size_t offset = merged.size();
    merged.insert(merged.end(), src.begin() + view.byteOffset,
                  src.begin() + view.byteOffset + view.byteLength);
    view.buffer = 0;
    view.byteOffset = offset;
  }
  for (auto& image : model.images) {
    if (image.bufferView >= 0 || image.image.empty()) continue;  // already in a view, or missing
    pad4(merged);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = merged.size();
    view.byteLength = image.image.size();
    merged.insert(merged.end(), image.image.begin(), image.image.end());
    image.mimeType = mime_of(image.image, image.mimeType);
    image.bufferView = int(model.bufferViews.size());
    image.uri.clear();
    model.bufferViews.push_back(view);
  }
  pad4(merged);
  tinygltf::Buffer buffer;
  buffer.data = std::move(merged);
  model.buffers = {std::move(buffer)};
}

// The validator warns when a joint index is non-zero where its weight is zero (the index is
// unused either way); such indices are set to 0 in the merged buffer. Sparse accessors are left.
void clear_unused_joint_indices(tinygltf::Model& model) {
  std::set<std::pair<int, int>> done;
  for (const auto& mesh : model.meshes)
    for (const auto& prim : mesh.primitives)
      for (int set = 0;; ++set) {
        const auto j = prim.attributes.find("JOINTS_" + std::to_string(set));
        const auto w = prim.attributes.find("WEIGHTS_" + std::to_string(set));
        if (j == prim.attributes.end() || w == prim.attributes.end()) break;
        if (!done.insert({j->second, w->second}).second) continue;
        const auto& ja = model.accessors.at(j->second);
        const auto& wa = model.accessors.at(w->second);
        if (ja.sparse.isSparse || ja.bufferView < 0 || ja.count != wa.count) continue;
        const auto weights = read_floats(model, w->second, TINYGLTF_TYPE_VEC4, "WEIGHTS");
        const auto& view = model.bufferViews[ja.bufferView];
        const size_t size = ja.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ? 1 : 2;
        const size_t stride = view.byteStride ? view.byteStride : 4 * size;
        unsigned char* base =
            model.buffers[view.buffer].data.data() + view.byteOffset + ja.byteOffset;
        for (size_t v = 0; v < ja.count; ++v)
          for (int c = 0; c < 4; ++c)
            if (weights[v * 4 + c] == 0) std::memset(base + v * stride + c * size, 0, size);
        auto& bounds = model.accessors[j->second];
        if (bounds.minValues.size() == 4 && bounds.maxValues.size() == 4) {
          const auto joints = read_uints(model, j->second, TINYGLTF_TYPE_VEC4, "JOINTS");
          bounds.minValues.assign(4, 65535);
          bounds.maxValues.assign(4, 0);
          for (size_t i = 0; i < joints.size(); ++i) {
            bounds.minValues[i % 4] = std::min<double>(bounds.minValues[i % 4], joints[i]);
            bounds.maxValues[i % 4] = std::max<double>(bounds.maxValues[i % 4], joints[i]);
          }
        }
      }
}

// Channels may not target a node given by a matrix: write animated nodes as TRS.
void matrices_to_trs(tinygltf::Model& model, const std::vector<int>& nodes,
                     const std::vector<Transform>& rest) {
  for (int n : nodes) {
    auto& node = model.nodes[n];
    if (node.matrix.empty()) continue;
    node.matrix.clear();
    const Transform& t = rest[n];
    node.translation = {t.translation.x(), t.translation.y(), t.translation.z()};
    node.rotation = {t.rotation.x(), t.rotation.y(), t.rotation.z(), t.rotation.w()};
    node.scale = {t.scale.x(), t.scale.y(), t.scale.z()};
  }
}

// glTF ignores a skinned mesh node's own transform and its parents'; the validator warns unless
// such a node sits at the scene root with no transform, so move it there.
void skinned_meshes_to_root(tinygltf::Model& model, const std::vector<int>& node_parent) {
  if (model.scenes.empty()) return;
  const int scene = model.defaultScene >= 0 ? model.defaultScene : 0;
  for (int n = 0; n < int(model.nodes.size()); ++n) {
    auto& node = model.nodes[n];
    if (node.skin < 0 || node.mesh < 0) continue;
    node.matrix.clear();
    node.translation.clear();
    node.rotation.clear();
    node.scale.clear();
    const int p = node_parent[n];
    if (p < 0) continue;
    auto& siblings = model.nodes[p].children;
    siblings.erase(std::remove(siblings.begin(), siblings.end(), n), siblings.end());
    model.scenes[scene].nodes.push_back(n);
  }
}

// Appends float data as an accessor of a shared animation buffer view.
int add_accessor(tinygltf::Model& model, std::vector<unsigned char>& data, int view,
                 const std::vector<float>& values, int type, bool min_max) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.byteOffset = data.size();
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.type = type;
  const int width = tinygltf::GetNumComponentsInType(type);
  a.count = values.size() / width;
  if (min_max) {
    a.minValues.assign(width, INFINITY);
    a.maxValues.assign(width, -INFINITY);
    for (size_t i = 0; i < values.size(); ++i) {
      a.minValues[i % width] = std::min<double>(a.minValues[i % width], values[i]);
      a.maxValues[i % width] = std::max<double>(a.maxValues[i % width], values[i]);
    }
  }
  const size_t bytes = values.size() * sizeof(float);
  data.resize(data.size() + bytes);
  std::memcpy(data.data() + a.byteOffset, values.data(), bytes);
  model.accessors.push_back(a);
  return int(model.accessors.size()) - 1;
}

// Throws unless the motion fits the asset's skeleton and every frame is finite.
void check_motion(const Asset& asset, const Motion& motion, const std::string& path) {
  const int J = asset.skeleton.num_joints(), L = motion.frames;
  if (motion.joints != J || int(motion.rotations.size()) != L * J ||
      int(motion.root_translations.size()) != L)
    throw Error(path + ": motion has " + std::to_string(motion.joints) + " joints and " +
                std::to_string(L) + " frames, the asset's skeleton " + std::to_string(J) +
                " joints (or the motion's arrays disagree)");
  if (L < 1 || !(motion.fps > 0))
    throw InputError(path + ": motion needs at least one frame and a positive fps");
  for (int f = 0; f < L; ++f) {
    bool finite = motion.root_translations[f].allFinite();
    for (int j = 0; j < J; ++j) finite = finite && motion.rotation(f, j).coeffs().allFinite();
    if (!finite) throw Error(path + ": motion frame " + std::to_string(f) + " is not finite");
  }
}

// The exported file's node tree: the source's, plus the root joint's node when the export adds
// one. node_parent, node_order, node_rest per node; joint_nodes [J].
struct NodeTree {
  std::vector<int> node_parent, node_order;
  std::vector<Transform> node_rest;
  std::vector<int> joint_nodes;
};

// The importer added a root joint above trees with no common node; the validator requires a
// skin's joints to share a root, so the export adds that node, above the trees' top nodes.
void add_root_node(const Skeleton& sk, tinygltf::Model& model, NodeTree& tree) {
  auto& node_parent = tree.node_parent;
  const int J = sk.num_joints();
  const int added = int(model.nodes.size());
  tinygltf::Node root;
  root.name = sk.names[0];
  const int scene = model.defaultScene >= 0 ? model.defaultScene : 0;
  if (model.scenes.empty()) model.scenes.emplace_back();
  auto& roots = model.scenes[scene].nodes;
  for (int j = 1; j < J; ++j) {
    if (sk.parents[j] != 0) continue;
    int top = tree.joint_nodes[j];
    while (node_parent[top] >= 0) top = node_parent[top];
    if (std::find(root.children.begin(), root.children.end(), top) != root.children.end()) continue;
    root.children.push_back(top);
    roots.erase(std::remove(roots.begin(), roots.end(), top), roots.end());
    node_parent[top] = added;
  }
  roots.push_back(added);
  model.nodes.push_back(root);
  node_parent.push_back(-1);
  tree.node_order.insert(tree.node_order.begin(), added);
  tree.node_rest.emplace_back();
  tree.joint_nodes[0] = added;
}

// Each joint node's local TRS per frame [J][L], in the asset's space. Node globals are rebuilt
// from FK (joint nodes) and rest transforms (other nodes), so that non-joint nodes between joints
// are accounted for.
std::vector<std::vector<Transform>> joint_node_tracks(const Asset& asset, const Motion& motion,
                                                      const NodeTree& tree, int N) {
  const Skeleton& sk = asset.skeleton;
  const int J = sk.num_joints(), L = motion.frames;
  std::vector<int> joint_of_node(N, -1);
  for (int j = 0; j < J; ++j) joint_of_node[tree.joint_nodes[j]] = j;
  const Eigen::Matrix4f to_asset = asset.normalization.inverse();
  std::vector<std::vector<Transform>> node_track(J);  // [J][L]
  for (int f = 0; f < L; ++f) {
    const auto g = global_transforms(sk, motion, f);
    std::vector<Eigen::Matrix4f> node_global(N);
    for (int n : tree.node_order) {
      const int p = tree.node_parent[n];
      const Eigen::Matrix4f parent = p < 0 ? Eigen::Matrix4f::Identity() : node_global[p];
      const int j = joint_of_node[n];
      if (j < 0) {
        node_global[n] = parent * tree.node_rest[n].matrix();
        continue;
      }
      node_global[n] = to_asset * g[j];
      node_track[j].push_back(Transform::from_matrix(parent.inverse() * node_global[n]));
    }
  }
  return node_track;
}

// Adds the clip, first of the file's animations: every joint node's rotation per frame, and its
// translation where it moves (always for the root), in one new buffer view.
void add_clip(const Skeleton& sk, const Motion& motion, const NodeTree& tree,
              const std::vector<std::vector<Transform>>& node_track, const std::string& clip_name,
              tinygltf::Model& model) {
  const int J = sk.num_joints(), L = motion.frames;
  std::vector<unsigned char>& data = model.buffers[0].data;
  tinygltf::BufferView view;  // animation data: no target, no stride
  view.buffer = 0;
  view.byteOffset = data.size();
  const int view_index = int(model.bufferViews.size());
  std::vector<unsigned char> anim;
  std::vector<float> times(L);
  for (int f = 0; f < L; ++f) times[f] = f / motion.fps;
  tinygltf::Animation clip;
  clip.name = clip_name;
  const int input = add_accessor(model, anim, view_index, times, TINYGLTF_TYPE_SCALAR, true);
  auto add_channel = [&](int node, const char* target, const std::vector<float>& values, int type) {
    add_linear_channel(clip, input, add_accessor(model, anim, view_index, values, type, false),
                       node, target);
  };
  for (int j = 0; j < J; ++j) {
    const int n = tree.joint_nodes[j];
    const Transform& rest = tree.node_rest[n];
    std::vector<float> rotations, translations;
    float moved = 0;
    Eigen::Quaternionf previous = rest.rotation;
    for (const auto& t : node_track[j]) {
      Eigen::Quaternionf q = t.rotation.normalized();
      if (q.dot(previous) < 0) q.coeffs() = -q.coeffs();  // one hemisphere: short slerps
      previous = q;
      rotations.insert(rotations.end(), {q.x(), q.y(), q.z(), q.w()});
      translations.insert(translations.end(),
                          {t.translation.x(), t.translation.y(), t.translation.z()});
      moved = std::max(moved,
                       (t.translation - rest.translation).norm() / (1 + rest.translation.norm()));
    }
    add_channel(n, "rotation", rotations, TINYGLTF_TYPE_VEC4);
    const int p = sk.parents[j];
    if (p < 0 || moved > 1e-5f) add_channel(n, "translation", translations, TINYGLTF_TYPE_VEC3);
  }
  data.insert(data.end(), anim.begin(), anim.end());
  view.byteLength = anim.size();
  pad4(data);
  model.bufferViews.push_back(view);
  model.animations.insert(model.animations.begin(), clip);
}

}  // namespace

void export_glb(const Asset& asset, const Motion& motion, const std::string& path,
                const GlbExportOptions& options) {
  if (!asset.source) throw Error(asset.path + ": asset has no glTF source to export from");
  const GltfSource& s = *asset.source;
  check_motion(asset, motion, path);

  tinygltf::Model model = s.model;
  if (!options.keep_clips) model.animations.clear();
  merge_buffers(model);
  NodeTree tree{s.node_parent, s.node_order, s.node_rest, asset.joint_nodes};
  if (tree.joint_nodes[0] < 0) add_root_node(asset.skeleton, model, tree);
  skinned_meshes_to_root(model, tree.node_parent);
  matrices_to_trs(model, tree.joint_nodes, tree.node_rest);
  clear_unused_joint_indices(model);
  const auto node_track = joint_node_tracks(asset, motion, tree, int(model.nodes.size()));
  add_clip(asset.skeleton, motion, tree, node_track, options.clip_name, model);
  model.asset.generator = "SkelMo";
  if (model.asset.version.empty()) model.asset.version = "2.0";

  tinygltf::TinyGLTF writer;
  std::ostringstream out;
  if (!writer.WriteGltfSceneToStream(&model, out, false, true))
    throw Error(path + ": tinygltf could not serialize the GLB");
  write_file_atomic(path, out.str());
}

}  // namespace skelmo
