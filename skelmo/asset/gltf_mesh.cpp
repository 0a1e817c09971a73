// Geometry of an import: every mesh and primitive merged into one skinned mesh, with materials
// and base colour textures (decoded with OpenCV).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <optional>

#include "skelmo/asset/gltf_source.h"
#include "skelmo/core/error.h"
#include "skelmo/core/image_size.h"
#include "skelmo/core/log.h"

namespace skelmo {
namespace {

cv::Mat decode_texture(const tinygltf::Model& model, int texture, const std::string& where) {
  if (texture < 0) return {};
  if (texture >= int(model.textures.size()))
    throw InputError(where + ": texture " + std::to_string(texture) + " out of range (" +
                     std::to_string(model.textures.size()) + " textures)");
  const int source = model.textures[texture].source;
  if (source < 0 || source >= int(model.images.size()))
    throw InputError(where + ": texture " + std::to_string(texture) + ": image " +
                     std::to_string(source) + " out of range (" +
                     std::to_string(model.images.size()) + " images)");
  const auto& image = model.images[source];
  const std::string at = where + ": image " + std::to_string(source);
  if (image.image.empty()) {
    log::get("asset")->warn("{}: no image data ('{}' missing?): using the base colour only", at,
                            image.uri);
    return {};
  }
  check_image_size(image.image.data(), image.image.size(), at);  // before decoding allocates it
  cv::Mat bytes(1, int(image.image.size()), CV_8U, const_cast<unsigned char*>(image.image.data()));
  cv::Mat decoded = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  if (decoded.empty()) throw InputError(at + ": cannot decode the image (PNG or JPEG expected)");
  if (decoded.depth() != CV_8U) decoded.convertTo(decoded, CV_8U, 1.0 / 257);
  cv::Mat rgb;
  switch (decoded.channels()) {
    case 1:
      cv::cvtColor(decoded, rgb, cv::COLOR_GRAY2RGB);
      break;
    case 4:
      cv::cvtColor(decoded, rgb, cv::COLOR_BGRA2RGB);
      break;  // alpha dropped
    default:
      cv::cvtColor(decoded, rgb, cv::COLOR_BGR2RGB);
      break;
  }
  return rgb;
}

std::vector<Material> read_materials(const tinygltf::Model& model, const std::string& file) {
  std::vector<Material> materials;
  for (size_t m = 0; m < model.materials.size(); ++m) {
    const auto& src = model.materials[m];
    Material mat;
    mat.name = src.name;
    const auto& f = src.pbrMetallicRoughness.baseColorFactor;
    if (f.size() == 4) mat.base_color = Eigen::Vector4d(f.data()).cast<float>();
    mat.texture = decode_texture(model, src.pbrMetallicRoughness.baseColorTexture.index,
                                 file + ": material " + std::to_string(m));
    materials.push_back(mat);
  }
  Material fallback;  // glTF's default material, for primitives without one
  fallback.name = "default";
  materials.push_back(fallback);
  return materials;
}

// The nodes of the default scene, parents and children [nodes]; every node if the file has no
// scene.
std::vector<bool> nodes_in_scene(const tinygltf::Model& model) {
  std::vector<bool> in_scene(model.nodes.size(), model.scenes.empty());
  if (!model.scenes.empty()) {
    const int scene = model.defaultScene >= 0 && model.defaultScene < int(model.scenes.size())
                          ? model.defaultScene
                          : 0;
    std::vector<int> queue(model.scenes[scene].nodes.begin(), model.scenes[scene].nodes.end());
    for (size_t i = 0; i < queue.size(); ++i) {
      in_scene[queue[i]] = true;
      for (int c : model.nodes[queue[i]].children) queue.push_back(c);
    }
  }
  return in_scene;
}

// How a mesh node's vertices are bound: by the chosen skin (rigid_joint -1), or, unskinned, to
// the joint it rides on.
struct NodeBinding {
  int rigid_joint = -1;
  Eigen::Matrix4f rigid_bind = Eigen::Matrix4f::Identity();
};

// Empty (with a warning) for a node whose mesh is left out: skinned by another skin, or neither
// skinned nor under a joint.
std::optional<NodeBinding> bind_node(const GltfSource& s, int n,
                                     const std::vector<int>& joint_of_node,
                                     const std::vector<Eigen::Matrix4f>& rest_global,
                                     const std::vector<Eigen::Matrix4f>& node_global,
                                     const SkinnedMesh& mesh) {
  const auto& node = s.model.nodes[n];
  const std::string node_where = s.file + ": node " + std::to_string(n);
  NodeBinding binding;
  if (node.skin >= 0 && node.skin != s.skin) {
    log::get("asset")->warn("{}: mesh {} uses skin {}, not the chosen skin {}: left out",
                            node_where, node.mesh, node.skin, s.skin);
    return std::nullopt;
  }
  if (node.skin < 0) {
    int a = n;
    while (a >= 0 && joint_of_node[a] < 0) a = s.node_parent[a];
    if (a < 0) {
      log::get("asset")->warn("{}: mesh {} is neither skinned nor under a joint: left out",
                              node_where, node.mesh);
      return std::nullopt;
    }
    binding.rigid_joint = joint_of_node[a];
    // Bind so that G_j * inverse_bind[j] * bind_v = G_j * G_j,rest^-1 * G_node,rest * v.
    binding.rigid_bind = mesh.inverse_bind[binding.rigid_joint].inverse() *
                         rest_global[binding.rigid_joint].inverse() * node_global[n];
  }
  return binding;
}

// The accessor of a primitive's attribute, -1 if it has none.
int attribute(const tinygltf::Primitive& prim, const std::string& name) {
  const auto it = prim.attributes.find(name);
  return it == prim.attributes.end() ? -1 : it->second;
}

// The component types glTF 2.0 allows for each attribute (spec 3.7.2.1; quantized positions need
// KHR_mesh_quantization, which SkelMo does not read): InputError naming the attribute otherwise.
void check_components(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                      const std::string& name, const std::string& where) {
  const int index = attribute(prim, name);
  if (index < 0 || index >= int(model.accessors.size())) return;  // read_* names a bad index
  const auto& a = model.accessors[size_t(index)];
  const int c = a.componentType;
  const bool is_float = c == TINYGLTF_COMPONENT_TYPE_FLOAT;
  const bool unsigned_int =
      c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE || c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  bool ok;
  const char* allowed;
  if (name == "POSITION" || name == "NORMAL" || name == "TANGENT") {
    ok = is_float;
    allowed = "float";
  } else if (name.rfind("JOINTS_", 0) == 0) {
    ok = unsigned_int && !a.normalized;
    allowed = "unsigned byte or short";
  } else {  // TEXCOORD_n, COLOR_n, WEIGHTS_n
    ok = is_float || (unsigned_int && a.normalized);
    allowed = "float, or normalized unsigned byte or short";
  }
  if (!ok)
    throw InputError(where + " " + name + " (accessor " + std::to_string(index) +
                     "): componentType " + std::to_string(c) + (a.normalized ? " normalized" : "") +
                     " is not allowed (glTF 2.0: " + allowed + ")");
}

// A primitive's vertex attributes and triangles, counts and index ranges checked.
struct PrimitiveData {
  int V = 0;
  std::vector<float> positions;     // [V * 3]
  std::vector<float> normals, uvs;  // [V * 3], [V * 2] or empty
  std::vector<float> colors;        // [V * 3] or [V * 4] (color4) or empty
  bool color4 = false;
  std::vector<uint32_t> indices;  // [3 * faces] into this primitive's vertices
};

// total_vertices counts the vertices merged so far, this primitive's included, against
// data.max_vertices.
PrimitiveData read_primitive(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                             const std::string& where, int max_vertices, long& total_vertices) {
  PrimitiveData d;
  if (attribute(prim, "POSITION") < 0) throw InputError(where + ": no POSITION attribute");
  for (const auto& [name, index] : prim.attributes) check_components(model, prim, name, where);
  d.positions =
      read_floats(model, attribute(prim, "POSITION"), TINYGLTF_TYPE_VEC3, where + " POSITION");
  const int V = d.V = int(d.positions.size() / 3);
  total_vertices += V;
  if (total_vertices > max_vertices)
    throw InputError(
        where + ": " + std::to_string(total_vertices) +
        " vertices so far, more than data.max_vertices = " + std::to_string(max_vertices));
  auto optional = [&](const char* name, int type, int width) {
    std::vector<float> v;
    if (attribute(prim, name) < 0) return v;
    v = read_floats(model, attribute(prim, name), type, where + " " + name);
    if (v.size() != size_t(V) * width)
      throw InputError(where + " " + name + ": " + std::to_string(v.size() / width) +
                       " elements, POSITION has " + std::to_string(V));
    return v;
  };
  d.normals = optional("NORMAL", TINYGLTF_TYPE_VEC3, 3);
  d.uvs = optional("TEXCOORD_0", TINYGLTF_TYPE_VEC2, 2);
  const int color = attribute(prim, "COLOR_0");
  d.color4 = color >= 0 && color < int(model.accessors.size()) &&
             model.accessors[color].type == TINYGLTF_TYPE_VEC4;
  d.colors =
      optional("COLOR_0", d.color4 ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3, d.color4 ? 4 : 3);
  if (prim.indices >= 0) {
    d.indices = read_uints(model, prim.indices, TINYGLTF_TYPE_SCALAR, where + " indices");
  } else {
    for (int v = 0; v < V; ++v) d.indices.push_back(v);
  }
  if (d.indices.size() % 3 != 0)
    throw InputError(where + ": " + std::to_string(d.indices.size()) +
                     " indices, not a multiple of 3 (triangles)");
  for (size_t i = 0; i < d.indices.size(); ++i)
    if (d.indices[i] >= uint32_t(V))
      throw InputError(where + " indices: element " + std::to_string(i) + " = " +
                       std::to_string(d.indices[i]) + " out of range (" + std::to_string(V) +
                       " vertices)");
  return d;
}

using Influences = std::vector<std::vector<std::pair<int, float>>>;  // [V] (joint, weight)

// Skin influences [V] from every JOINTS_n / WEIGHTS_n pair, skin joint indices mapped to the
// skeleton's joints; zero weights dropped.
Influences read_influences(const GltfSource& s, const tinygltf::Primitive& prim,
                           const std::vector<int>& joint_of_node, int V, const std::string& where) {
  const auto& model = s.model;
  const auto& skin = model.skins[s.skin];
  Influences influences(V);
  for (int set = 0;; ++set) {
    const std::string jn = "JOINTS_" + std::to_string(set), wn = "WEIGHTS_" + std::to_string(set);
    if (attribute(prim, jn) < 0 && attribute(prim, wn) < 0) {
      if (set == 0) throw InputError(where + ": skinned, but no JOINTS_0 and WEIGHTS_0");
      break;
    }
    if (attribute(prim, jn) < 0 || attribute(prim, wn) < 0)
      throw InputError(where + ": " + (attribute(prim, jn) < 0 ? wn : jn) + " without " +
                       (attribute(prim, jn) < 0 ? jn : wn));
    const auto joints =
        read_uints(model, attribute(prim, jn), TINYGLTF_TYPE_VEC4, where + " " + jn);
    const auto weights =
        read_floats(model, attribute(prim, wn), TINYGLTF_TYPE_VEC4, where + " " + wn);
    if (joints.size() != size_t(V) * 4 || weights.size() != size_t(V) * 4)
      throw InputError(where + " " + jn + "/" + wn + ": " + std::to_string(joints.size() / 4) +
                       " and " + std::to_string(weights.size() / 4) + " elements, POSITION has " +
                       std::to_string(V));
    for (int v = 0; v < V; ++v)
      for (int c = 0; c < 4; ++c) {
        const float w = weights[size_t(v) * 4 + c];
        if (w < 0)
          throw InputError(where + " " + wn + ": element " + std::to_string(v) +
                           " has a negative weight");
        if (w == 0) continue;
        const uint32_t k = joints[size_t(v) * 4 + c];
        if (k >= skin.joints.size())
          throw InputError(where + " " + jn + ": element " + std::to_string(v) + " uses joint " +
                           std::to_string(k) + ", out of range (skin " + std::to_string(s.skin) +
                           " has " + std::to_string(skin.joints.size()) + " joints)");
        influences[v].push_back({joint_of_node[skin.joints[k]], w});
      }
  }
  return influences;
}

// Appends the primitive's vertices with their attributes and influences (a rigidly bound
// primitive moved into its joint's bind space). Missing normals, UVs and colours get
// placeholders here; merge_meshes drops an attribute no primitive has.
void append_vertices(const PrimitiveData& d, Influences& influences, const NodeBinding& binding,
                     SkinnedMesh& mesh) {
  const auto& positions = d.positions;
  const auto &normals = d.normals, &uvs = d.uvs, &colors = d.colors;
  const bool color4 = d.color4;
  const int rigid_joint = binding.rigid_joint;
  const Eigen::Matrix4f& rigid_bind = binding.rigid_bind;
  for (int v = 0; v < d.V; ++v) {
    Eigen::Vector3f b(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
    if (rigid_joint >= 0) b = (rigid_bind * b.homogeneous()).head<3>();
    mesh.bind_vertices.push_back(b);
    mesh.vertices.push_back(b);  // replaced by the skinned rest pose below
    if (!normals.empty()) {
      Eigen::Vector3f nb(normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]);
      if (rigid_joint >= 0) nb = rigid_bind.topLeftCorner<3, 3>() * nb;
      mesh.bind_normals.push_back(nb);
    }
    mesh.uvs.push_back(uvs.empty() ? Eigen::Vector2f::Zero()
                                   : Eigen::Vector2f(uvs[2 * v], uvs[2 * v + 1]));
    Eigen::Vector4f color = Eigen::Vector4f::Ones();
    if (!colors.empty())
      for (int c = 0; c < (color4 ? 4 : 3); ++c)
        color[c] = colors[size_t(v) * (color4 ? 4 : 3) + c];
    mesh.colors.push_back(color);
    // A vertex without weight rides on the root (glTF leaves it undefined).
    if (influences[v].empty()) influences[v].push_back({0, 1.0f});
    mesh.add_influences(influences[v]);
  }
}

// Appends the primitive's triangles, offset by `base` (its first vertex in the mesh), with its
// material (the fallback, last, for none).
void append_faces(const tinygltf::Primitive& prim, const std::vector<uint32_t>& indices, int base,
                  const std::string& where, SkinnedMesh& mesh) {
  const int material = prim.material < 0 ? int(mesh.materials.size()) - 1 : prim.material;
  if (material >= int(mesh.materials.size()) - 1 && prim.material >= 0)
    throw InputError(where + ": material " + std::to_string(prim.material) + " out of range (" +
                     std::to_string(mesh.materials.size() - 1) + " materials)");
  for (size_t i = 0; i < indices.size(); i += 3) {
    mesh.faces.emplace_back(base + int(indices[i]), base + int(indices[i + 1]),
                            base + int(indices[i + 2]));
    mesh.face_materials.push_back(material);
  }
}

// Which optional attributes the merged primitives had.
struct AttributesSeen {
  bool all_normals = true, any_uv = false, any_color = false;
};

// The rest pose: glTF skinning with the rest globals [J], for vertices and normals.
void skin_rest_pose(const std::vector<Eigen::Matrix4f>& rest_global, SkinnedMesh& mesh) {
  mesh.vertices = skin_vertices(mesh, rest_global);
  if (mesh.bind_normals.empty()) return;
  mesh.normals.resize(mesh.bind_normals.size());
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    for (int i = mesh.influence_offsets[v]; i < mesh.influence_offsets[v + 1]; ++i) {
      const int j = mesh.influence_joints[i];
      sum += mesh.influence_weights[i] *
             ((rest_global[j] * mesh.inverse_bind[j]).topLeftCorner<3, 3>() * mesh.bind_normals[v]);
    }
    mesh.normals[v] = sum.normalized();
  }
}

}  // namespace

void merge_meshes(const GltfSource& s, const std::vector<int>& joint_of_node,
                  const std::vector<Eigen::Matrix4f>& rest_global,
                  const std::vector<Eigen::Matrix4f>& node_global, int max_vertices,
                  SkinnedMesh& mesh) {
  const auto& model = s.model;
  const std::string& path = s.file;
  mesh.materials = read_materials(model, path);
  const std::vector<bool> in_scene = nodes_in_scene(model);
  AttributesSeen seen;
  long total_vertices = 0;
  for (int n : s.node_order) {
    const auto& node = model.nodes[n];
    if (node.mesh < 0 || !in_scene[n]) continue;
    const auto binding = bind_node(s, n, joint_of_node, rest_global, node_global, mesh);
    if (!binding) continue;
    const auto& src_mesh = model.meshes[node.mesh];
    for (size_t p = 0; p < src_mesh.primitives.size(); ++p) {
      const auto& prim = src_mesh.primitives[p];
      const std::string where =
          path + ": mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(p);
      if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) {
        log::get("asset")->warn("{}: mode {} (not triangles): left out", where, prim.mode);
        continue;
      }
      const PrimitiveData d = read_primitive(model, prim, where, max_vertices, total_vertices);
      // An unskinned primitive rides wholly on its joint.
      Influences influences =
          binding->rigid_joint >= 0
              ? Influences(d.V, std::vector<std::pair<int, float>>{{binding->rigid_joint, 1.0f}})
              : read_influences(s, prim, joint_of_node, d.V, where);
      const int base = mesh.num_vertices();
      append_vertices(d, influences, *binding, mesh);
      seen.all_normals = seen.all_normals && !d.normals.empty();
      seen.any_uv = seen.any_uv || !d.uvs.empty();
      seen.any_color = seen.any_color || !d.colors.empty();
      append_faces(prim, d.indices, base, where, mesh);
    }
  }
  if (mesh.num_vertices() == 0)
    throw InputError(path + ": skin " + std::to_string(s.skin) +
                     ": no triangle mesh is skinned to it or attached to its joints");
  if (!seen.all_normals) mesh.bind_normals.clear();
  if (!seen.any_uv) mesh.uvs.clear();
  if (!seen.any_color) mesh.colors.clear();
  skin_rest_pose(rest_global, mesh);
}

}  // namespace skelmo
