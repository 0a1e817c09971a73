// Geometry of an import: every mesh and primitive merged into one skinned mesh, with materials
// and base colour textures (decoded with OpenCV).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "skelmo/asset/gltf_source.h"
#include "skelmo/core/error.h"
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

}  // namespace

void merge_meshes(const GltfSource& s, const std::vector<int>& joint_of_node,
                  const std::vector<Eigen::Matrix4f>& rest_global,
                  const std::vector<Eigen::Matrix4f>& node_global, int max_vertices,
                  SkinnedMesh& mesh) {
  const auto& model = s.model;
  const int N = int(model.nodes.size());
  const std::string& path = s.file;
  const auto& skin = model.skins[s.skin];
  const std::string skin_where = path + ": skin " + std::to_string(s.skin);
  mesh.materials = read_materials(model, path);
  std::vector<bool> in_scene(N, model.scenes.empty());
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
  bool all_normals = true, any_uv = false, any_color = false;
  long total_vertices = 0;
  for (int n : s.node_order) {
    const auto& node = model.nodes[n];
    if (node.mesh < 0 || !in_scene[n]) continue;
    const std::string node_where = path + ": node " + std::to_string(n);
    int rigid_joint = -1;  // for an unskinned mesh: the joint it rides on
    Eigen::Matrix4f rigid_bind = Eigen::Matrix4f::Identity();
    if (node.skin >= 0 && node.skin != s.skin) {
      log::get("asset")->warn("{}: mesh {} uses skin {}, not the chosen skin {}: left out",
                              node_where, node.mesh, node.skin, s.skin);
      continue;
    }
    if (node.skin < 0) {
      int a = n;
      while (a >= 0 && joint_of_node[a] < 0) a = s.node_parent[a];
      if (a < 0) {
        log::get("asset")->warn("{}: mesh {} is neither skinned nor under a joint: left out",
                                node_where, node.mesh);
        continue;
      }
      rigid_joint = joint_of_node[a];
      // Bind so that G_j * inverse_bind[j] * bind_v = G_j * G_j,rest^-1 * G_node,rest * v.
      rigid_bind = mesh.inverse_bind[rigid_joint].inverse() * rest_global[rigid_joint].inverse() *
                   node_global[n];
    }
    const auto& src_mesh = model.meshes[node.mesh];
    for (size_t p = 0; p < src_mesh.primitives.size(); ++p) {
      const auto& prim = src_mesh.primitives[p];
      const std::string where =
          path + ": mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(p);
      if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) {
        log::get("asset")->warn("{}: mode {} (not triangles): left out", where, prim.mode);
        continue;
      }
      auto attribute = [&](const char* name) {
        const auto it = prim.attributes.find(name);
        return it == prim.attributes.end() ? -1 : it->second;
      };
      if (attribute("POSITION") < 0) throw InputError(where + ": no POSITION attribute");
      const auto positions =
          read_floats(model, attribute("POSITION"), TINYGLTF_TYPE_VEC3, where + " POSITION");
      const int V = int(positions.size() / 3);
      total_vertices += V;
      if (total_vertices > max_vertices)
        throw InputError(
            where + ": " + std::to_string(total_vertices) +
            " vertices so far, more than data.max_vertices = " + std::to_string(max_vertices));
      auto optional = [&](const char* name, int type, int width) {
        std::vector<float> v;
        if (attribute(name) < 0) return v;
        v = read_floats(model, attribute(name), type, where + " " + name);
        if (v.size() != size_t(V) * width)
          throw InputError(where + " " + name + ": " + std::to_string(v.size() / width) +
                           " elements, POSITION has " + std::to_string(V));
        return v;
      };
      const auto normals = optional("NORMAL", TINYGLTF_TYPE_VEC3, 3);
      const auto uvs = optional("TEXCOORD_0", TINYGLTF_TYPE_VEC2, 2);
      const bool color4 = attribute("COLOR_0") >= 0 &&
                          attribute("COLOR_0") < int(model.accessors.size()) &&
                          model.accessors[attribute("COLOR_0")].type == TINYGLTF_TYPE_VEC4;
      const auto colors =
          optional("COLOR_0", color4 ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3, color4 ? 4 : 3);
      std::vector<uint32_t> indices;
      if (prim.indices >= 0) {
        indices = read_uints(model, prim.indices, TINYGLTF_TYPE_SCALAR, where + " indices");
      } else {
        for (int v = 0; v < V; ++v) indices.push_back(v);
      }
      if (indices.size() % 3 != 0)
        throw InputError(where + ": " + std::to_string(indices.size()) +
                         " indices, not a multiple of 3 (triangles)");
      for (size_t i = 0; i < indices.size(); ++i)
        if (indices[i] >= uint32_t(V))
          throw InputError(where + " indices: element " + std::to_string(i) + " = " +
                           std::to_string(indices[i]) + " out of range (" + std::to_string(V) +
                           " vertices)");
      // Skin influences from every JOINTS_n / WEIGHTS_n pair.
      std::vector<std::vector<std::pair<int, float>>> influences(V);
      if (rigid_joint >= 0) {
        for (auto& inf : influences) inf.push_back({rigid_joint, 1.0f});
      } else {
        for (int set = 0;; ++set) {
          const std::string jn = "JOINTS_" + std::to_string(set),
                            wn = "WEIGHTS_" + std::to_string(set);
          if (attribute(jn.c_str()) < 0 && attribute(wn.c_str()) < 0) {
            if (set == 0) throw InputError(where + ": skinned, but no JOINTS_0 and WEIGHTS_0");
            break;
          }
          if (attribute(jn.c_str()) < 0 || attribute(wn.c_str()) < 0)
            throw InputError(where + ": " + (attribute(jn.c_str()) < 0 ? wn : jn) + " without " +
                             (attribute(jn.c_str()) < 0 ? jn : wn));
          const auto joints =
              read_uints(model, attribute(jn.c_str()), TINYGLTF_TYPE_VEC4, where + " " + jn);
          const auto weights =
              read_floats(model, attribute(wn.c_str()), TINYGLTF_TYPE_VEC4, where + " " + wn);
          if (joints.size() != size_t(V) * 4 || weights.size() != size_t(V) * 4)
            throw InputError(where + " " + jn + "/" + wn + ": " +
                             std::to_string(joints.size() / 4) + " and " +
                             std::to_string(weights.size() / 4) + " elements, POSITION has " +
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
                throw InputError(where + " " + jn + ": element " + std::to_string(v) +
                                 " uses joint " + std::to_string(k) + ", out of range (skin " +
                                 std::to_string(s.skin) + " has " +
                                 std::to_string(skin.joints.size()) + " joints)");
              influences[v].push_back({joint_of_node[skin.joints[k]], w});
            }
        }
      }
      const int base = mesh.num_vertices();
      for (int v = 0; v < V; ++v) {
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
      all_normals = all_normals && !normals.empty();
      any_uv = any_uv || !uvs.empty();
      any_color = any_color || !colors.empty();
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
  }
  if (mesh.num_vertices() == 0)
    throw InputError(skin_where + ": no triangle mesh is skinned to it or attached to its joints");
  if (!all_normals) mesh.bind_normals.clear();
  if (!any_uv) mesh.uvs.clear();
  if (!any_color) mesh.colors.clear();

  // The rest pose: glTF skinning with the rest globals.
  mesh.vertices = skin_vertices(mesh, rest_global);
  if (!mesh.bind_normals.empty()) {
    mesh.normals.resize(mesh.bind_normals.size());
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      Eigen::Vector3f sum = Eigen::Vector3f::Zero();
      for (int i = mesh.influence_offsets[v]; i < mesh.influence_offsets[v + 1]; ++i) {
        const int j = mesh.influence_joints[i];
        sum +=
            mesh.influence_weights[i] *
            ((rest_global[j] * mesh.inverse_bind[j]).topLeftCorner<3, 3>() * mesh.bind_normals[v]);
      }
      mesh.normals[v] = sum.normalized();
    }
  }
}

}  // namespace skelmo
