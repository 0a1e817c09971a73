#include "skelmo/asset/gltf_build.h"

#include <tiny_gltf.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "skelmo/asset/gltf_import.h"
#include "skelmo/asset/gltf_source.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"

namespace skelmo {
namespace {

std::vector<float> flat(const std::vector<Eigen::Vector3f>& v) {
  std::vector<float> out;
  for (const auto& x : v) out.insert(out.end(), {x.x(), x.y(), x.z()});
  return out;
}

void check_rig(const std::string& name, const Skeleton& skeleton, const SkinnedMesh& mesh) {
  skeleton.check(name);
  const size_t V = mesh.bind_vertices.size();
  if (V == 0 || mesh.faces.empty()) throw InputError(name + ": the mesh has no triangles");
  if (mesh.inverse_bind.size() != size_t(skeleton.num_joints()))
    throw InputError(name + ": " + std::to_string(mesh.inverse_bind.size()) +
                     " inverse bind matrices for " + std::to_string(skeleton.num_joints()) +
                     " joints (call SkinnedMesh::bind_to_rest)");
  if (mesh.influence_offsets.size() != V + 1)
    throw InputError(name + ": skin influences for " +
                     std::to_string(int(mesh.influence_offsets.size()) - 1) + " of " +
                     std::to_string(V) + " vertices");
  for (size_t v = 0; v < V; ++v)
    if (mesh.influence_offsets[v + 1] == mesh.influence_offsets[v])
      throw InputError(name + ": vertex " + std::to_string(v) + " has no skin influence");
}

// Joint nodes 0..J-1 (the skeleton's order), then the mesh node J, both at the scene root.
void add_nodes(const std::string& name, const Skeleton& skeleton, tinygltf::Model& model) {
  const int J = skeleton.num_joints();
  for (int j = 0; j < J; ++j) {
    tinygltf::Node node;
    node.name = skeleton.names[j];
    const Transform& t = skeleton.rest_local[j];
    node.translation = {t.translation.x(), t.translation.y(), t.translation.z()};
    node.rotation = {t.rotation.x(), t.rotation.y(), t.rotation.z(), t.rotation.w()};
    if (!t.scale.isOnes()) node.scale = {t.scale.x(), t.scale.y(), t.scale.z()};
    model.nodes.push_back(node);
  }
  for (int j = 1; j < J; ++j) model.nodes[skeleton.parents[j]].children.push_back(j);
  tinygltf::Node mesh_node;
  mesh_node.name = name;
  mesh_node.mesh = 0;
  mesh_node.skin = 0;
  model.nodes.push_back(mesh_node);
  tinygltf::Scene scene;
  scene.nodes = {0, J};
  model.scenes.push_back(scene);
  model.defaultScene = 0;
}

// The skin over joint nodes 0..J-1, with the mesh's inverse bind matrices [J].
void add_skin(const SkinnedMesh& mesh, int J, ModelWriter& w) {
  tinygltf::Skin skin;
  skin.skeleton = 0;
  for (int j = 0; j < J; ++j) skin.joints.push_back(j);
  std::vector<float> ibm;
  for (const auto& m : mesh.inverse_bind)
    ibm.insert(ibm.end(), m.data(), m.data() + 16);  // column-major
  skin.inverseBindMatrices =
      w.accessor(ibm, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, 16, 0);
  w.model.skins.push_back(skin);
}

// Vertex attributes [V], shared by every primitive: name -> accessor.
std::map<std::string, int> add_vertex_attributes(const SkinnedMesh& mesh, ModelWriter& w) {
  const size_t V = mesh.bind_vertices.size();
  std::map<std::string, int> attributes;
  attributes["POSITION"] = w.accessor(flat(mesh.bind_vertices), TINYGLTF_COMPONENT_TYPE_FLOAT,
                                      TINYGLTF_TYPE_VEC3, 3, kArrayBuffer, true);
  if (mesh.bind_normals.size() == V) {
    std::vector<Eigen::Vector3f> normals = mesh.bind_normals;
    for (auto& n : normals)
      n = n.norm() > 1e-12f ? Eigen::Vector3f(n.normalized()) : Eigen::Vector3f::UnitY();
    attributes["NORMAL"] = w.accessor(flat(normals), TINYGLTF_COMPONENT_TYPE_FLOAT,
                                      TINYGLTF_TYPE_VEC3, 3, kArrayBuffer);
  }
  if (mesh.uvs.size() == V) {
    std::vector<float> uv;
    for (const auto& t : mesh.uvs) uv.insert(uv.end(), {t.x(), t.y()});
    attributes["TEXCOORD_0"] =
        w.accessor(uv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, 2, kArrayBuffer);
  }
  if (mesh.colors.size() == V) {
    std::vector<float> c;
    for (const auto& x : mesh.colors) c.insert(c.end(), {x.x(), x.y(), x.z(), x.w()});
    attributes["COLOR_0"] =
        w.accessor(c, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, 4, kArrayBuffer);
  }
  // Influences in sets of four (JOINTS_k, WEIGHTS_k); unused slots are joint 0 with weight 0.
  const int sets = (mesh.max_influences() + 3) / 4;
  for (int k = 0; k < sets; ++k) {
    std::vector<uint16_t> joints(V * 4, 0);
    std::vector<float> weights(V * 4, 0.0f);
    for (size_t v = 0; v < V; ++v)
      for (int i = mesh.influence_offsets[v] + 4 * k, slot = 0;
           i < mesh.influence_offsets[v + 1] && slot < 4; ++i, ++slot) {
        joints[v * 4 + slot] = uint16_t(mesh.influence_joints[i]);
        weights[v * 4 + slot] = mesh.influence_weights[i];
      }
    attributes["JOINTS_" + std::to_string(k)] = w.accessor(
        joints, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, 4, kArrayBuffer);
    attributes["WEIGHTS_" + std::to_string(k)] =
        w.accessor(weights, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, 4, kArrayBuffer);
  }
  return attributes;
}

// Appends a glTF material for `source`: its base colour, and its texture as an embedded PNG
// (with the one linear, mipmapped sampler).
void add_material(const Material& source, ModelWriter& w) {
  tinygltf::Model& model = w.model;
  tinygltf::Material material;
  material.name = source.name;
  const Eigen::Vector4f c = source.base_color;
  material.pbrMetallicRoughness.baseColorFactor = {c.x(), c.y(), c.z(), c.w()};
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 1.0;
  if (source.has_texture()) {
    cv::Mat bgr;
    cv::cvtColor(source.texture, bgr,
                 source.texture.channels() == 4 ? cv::COLOR_RGBA2BGRA : cv::COLOR_RGB2BGR);
    std::vector<uchar> png;
    cv::imencode(".png", bgr, png);
    tinygltf::Image image;
    image.name = source.name;
    image.mimeType = "image/png";
    image.bufferView = w.view(png.data(), png.size(), 0);
    model.images.push_back(image);
    if (model.samplers.empty()) {
      tinygltf::Sampler sampler;
      sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
      sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
      model.samplers.push_back(sampler);
    }
    tinygltf::Texture texture;
    texture.source = int(model.images.size()) - 1;
    texture.sampler = 0;
    model.textures.push_back(texture);
    material.pbrMetallicRoughness.baseColorTexture.index = int(model.textures.size()) - 1;
  }
  model.materials.push_back(material);
}

// The mesh: one primitive per material that has faces, each with its own material.
void add_mesh(const std::string& name, const SkinnedMesh& mesh,
              const std::map<std::string, int>& attributes, ModelWriter& w) {
  tinygltf::Mesh gltf_mesh;
  gltf_mesh.name = name;
  const int M = int(std::max<size_t>(1, mesh.materials.size()));
  for (int m = 0; m < M; ++m) {
    std::vector<uint32_t> indices;
    for (size_t f = 0; f < mesh.faces.size(); ++f)
      if ((mesh.face_materials.empty() ? 0 : mesh.face_materials[f]) == m)
        indices.insert(indices.end(), {uint32_t(mesh.faces[f][0]), uint32_t(mesh.faces[f][1]),
                                       uint32_t(mesh.faces[f][2])});
    if (indices.empty()) continue;
    tinygltf::Primitive p;
    p.attributes = attributes;
    p.indices = w.accessor(indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, 1,
                           kElementArrayBuffer);
    p.material = int(w.model.materials.size());
    p.mode = TINYGLTF_MODE_TRIANGLES;
    gltf_mesh.primitives.push_back(p);
    add_material(m < int(mesh.materials.size()) ? mesh.materials[m] : Material{}, w);
  }
  w.model.meshes.push_back(gltf_mesh);
}

// One animation per clip: every joint node's rotation per frame and the root's translation,
// linearly interpolated. Throws unless the motion fits the skeleton and is finite.
void add_clip(const std::string& name, const Skeleton& skeleton, const NamedClip& clip,
              ModelWriter& w) {
  const Motion& motion = clip.motion;
  const int J = skeleton.num_joints(), L = motion.frames;
  if (motion.joints != J || L < 1 || int(motion.rotations.size()) != L * J ||
      int(motion.root_translations.size()) != L || !(motion.fps > 0))
    throw Error(name + ": clip '" + clip.name + "' has " + std::to_string(motion.joints) +
                " joints and " + std::to_string(L) + " frames for a skeleton of " +
                std::to_string(J) + " joints");
  std::vector<float> times(L), root(3 * size_t(L));
  for (int f = 0; f < L; ++f) {
    times[f] = f / motion.fps;
    for (int i = 0; i < 3; ++i) root[3 * f + i] = motion.root_translations[f][i];
  }
  tinygltf::Animation animation;
  animation.name = clip.name;
  const int input =
      w.accessor(times, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, 1, 0, true);
  auto channel = [&](int node, const char* path, const std::vector<float>& values, int type,
                     int width) {
    for (float v : values)
      if (!std::isfinite(v)) throw Error(name + ": clip '" + clip.name + "' is not finite");
    add_linear_channel(animation, input,
                       w.accessor(values, TINYGLTF_COMPONENT_TYPE_FLOAT, type, width, 0), node,
                       path);
  };
  for (int j = 0; j < J; ++j) {
    std::vector<float> q;
    Eigen::Quaternionf previous = skeleton.rest_local[j].rotation;
    for (int f = 0; f < L; ++f) {
      Eigen::Quaternionf r = motion.rotation(f, j).normalized();
      if (r.dot(previous) < 0) r.coeffs() = -r.coeffs();  // one hemisphere: short slerps
      previous = r;
      q.insert(q.end(), {r.x(), r.y(), r.z(), r.w()});
    }
    channel(j, "rotation", q, TINYGLTF_TYPE_VEC4, 4);
  }
  channel(0, "translation", root, TINYGLTF_TYPE_VEC3, 3);
  w.model.animations.push_back(animation);
}

}  // namespace

std::vector<unsigned char> build_glb(const std::string& name, const Skeleton& skeleton,
                                     const SkinnedMesh& mesh, const std::vector<NamedClip>& clips) {
  check_rig(name, skeleton, mesh);
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "SkelMo";
  model.buffers.resize(1);
  ModelWriter w{model, model.buffers[0].data};
  add_nodes(name, skeleton, model);
  add_skin(mesh, skeleton.num_joints(), w);
  const auto attributes = add_vertex_attributes(mesh, w);
  add_mesh(name, mesh, attributes, w);
  for (const auto& clip : clips) add_clip(name, skeleton, clip, w);
  model.buffers[0].data.resize((model.buffers[0].data.size() + 3) / 4 * 4, 0);

  tinygltf::TinyGLTF writer;
  std::ostringstream out;
  if (!writer.WriteGltfSceneToStream(&model, out, false, true))
    throw Error(name + ": could not serialize the glTF model");
  const std::string bytes = out.str();
  return {bytes.begin(), bytes.end()};
}

Asset make_asset(const std::string& name, const Skeleton& skeleton, const SkinnedMesh& mesh,
                 const ImportOptions& options) {
  static std::atomic<int> counter{0};
  const auto path =
      std::filesystem::temp_directory_path() /
      ("skelmo-rig-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".glb");
  const auto bytes = build_glb(name, skeleton, mesh);
  write_file_atomic(path.string(), std::string(bytes.begin(), bytes.end()));
  Asset asset;
  try {
    asset = import_gltf(path.string(), options);
  } catch (...) {
    std::filesystem::remove(path);
    throw;
  }
  std::filesystem::remove(path);
  asset.path = name;
  return asset;
}

}  // namespace skelmo
