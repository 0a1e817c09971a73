#include <algorithm>
#include <cmath>

#include "skelmo/asset/assimp_scene.h"
#include "skelmo/core/error.h"
#include "skelmo/core/log.h"

namespace skelmo::assimp {
namespace {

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

}  // namespace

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

}  // namespace skelmo::assimp
