#pragma once
// The rasterizer's view of an asset's skinned mesh: materials converted once (textures to 8-bit
// RGB), then posed per frame by linear blend skinning with smooth normals of the posed surface.
#include <vector>

#include "skelmo/asset/mesh.h"
#include "skelmo/render/rasterizer.h"

namespace skelmo::render {

// Faces, UVs, vertex colours and materials of `mesh`, posed at its rest vertices.
RenderMesh to_render_mesh(const SkinnedMesh& mesh);

// Sets `out`'s positions to the mesh skinned with one frame's joint globals [J], and its normals
// to the area-weighted normals of the posed triangles.
void pose(RenderMesh& out, const SkinnedMesh& mesh, const std::vector<Eigen::Matrix4f>& globals);

// Area-weighted vertex normals of a triangle mesh [V]; a vertex of no (or only degenerate)
// triangles gets a zero normal.
std::vector<Eigen::Vector3f> vertex_normals(const std::vector<Eigen::Vector3f>& positions,
                                            const std::vector<Eigen::Vector3i>& faces);

}  // namespace skelmo::render
