#include "skelmo/render/skinned.h"

#include <opencv2/imgproc.hpp>

#include "skelmo/asset/motion.h"

namespace skelmo::render {

RenderMesh to_render_mesh(const SkinnedMesh& mesh) {
  RenderMesh out;
  out.positions = mesh.vertices;
  out.faces = mesh.faces;
  out.uvs = mesh.uvs;
  out.face_materials = mesh.face_materials;
  for (const Eigen::Vector4f& c : mesh.colors) out.colors.push_back(c.head<3>());
  for (const skelmo::Material& m : mesh.materials) {
    Material r;
    r.base_color = m.base_color.head<3>();
    if (m.has_texture()) {
      if (m.texture.channels() == 4)
        cv::cvtColor(m.texture, r.texture, cv::COLOR_RGBA2RGB);
      else if (m.texture.channels() == 1)
        cv::cvtColor(m.texture, r.texture, cv::COLOR_GRAY2RGB);
      else
        r.texture = m.texture;
    }
    out.materials.push_back(r);
  }
  out.normals = vertex_normals(out.positions, out.faces);
  return out;
}

void pose(RenderMesh& out, const SkinnedMesh& mesh, const std::vector<Eigen::Matrix4f>& globals) {
  out.positions = skin_vertices(mesh, globals);
  out.normals = vertex_normals(out.positions, out.faces);
}

std::vector<Eigen::Vector3f> vertex_normals(const std::vector<Eigen::Vector3f>& positions,
                                            const std::vector<Eigen::Vector3i>& faces) {
  std::vector<Eigen::Vector3f> normals(positions.size(), Eigen::Vector3f::Zero());
  for (const Eigen::Vector3i& f : faces) {
    // The cross product's length is twice the area: summing it weights by area.
    const Eigen::Vector3f n =
        (positions[f[1]] - positions[f[0]]).cross(positions[f[2]] - positions[f[0]]);
    for (int k = 0; k < 3; ++k) normals[f[k]] += n;
  }
  for (Eigen::Vector3f& n : normals) {
    const float len = n.norm();
    if (len > 0.0f) n /= len;
  }
  return normals;
}

}  // namespace skelmo::render
