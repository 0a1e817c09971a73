#include "skelmo/render/rasterizer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "skelmo/core/error.h"

namespace skelmo::render {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// The G-buffer of pass 1: views into a Frame's depth, triangle and barycentric images.
struct GBuffer {
  int width, height;
  float* depth;  // [H*W] camera z
  int* tri;      // [H*W] face index or -1
  float* bary;   // [H*W*2] barycentrics (b1, b2) of the face's vertices 1 and 2
};

// A vertex of a triangle to raster: image position, 1/z, and its barycentric coordinates in the
// original face (differs from a corner only for vertices made by near-plane clipping).
struct ScreenVertex {
  float u, v, inv_z;
  float b1, b2;
};

// Pixel-exact edges: a pixel centre exactly on an edge shared by two triangles belongs to exactly
// one of them, because this rule is antisymmetric in the edge direction.
inline bool owns_edge(float a, float b) {
  return a > 0.0f || (a == 0.0f && b > 0.0f);
}

void raster_triangle(GBuffer& g, ScreenVertex p0, ScreenVertex p1, ScreenVertex p2, int face,
                     bool cull_back_faces) {
  float area = (p1.u - p0.u) * (p2.v - p0.v) - (p1.v - p0.v) * (p2.u - p0.u);
  if (!(std::abs(area) > 1e-12f)) return;  // degenerate, or NaN coordinates
  // Front faces (counter-clockwise in a y-up world) have negative area in y-down image space.
  if (area > 0.0f) {
    if (cull_back_faces) return;
  } else {
    std::swap(p1, p2);
    area = -area;
  }
  const float min_u = std::min({p0.u, p1.u, p2.u}), max_u = std::max({p0.u, p1.u, p2.u});
  const float min_v = std::min({p0.v, p1.v, p2.v}), max_v = std::max({p0.v, p1.v, p2.v});
  const int x0 = std::max(0, int(std::ceil(min_u - 0.5f)));
  const int x1 = std::min(g.width - 1, int(std::floor(max_u - 0.5f)));
  const int y0 = std::max(0, int(std::ceil(min_v - 0.5f)));
  const int y1 = std::min(g.height - 1, int(std::floor(max_v - 0.5f)));
  if (x0 > x1 || y0 > y1) return;

  // Edge functions e_k(x, y) = A_k x + B_k y + C_k, positive inside; e_k is the weight of vertex k.
  const float A0 = p1.v - p2.v, B0 = p2.u - p1.u, C0 = p1.u * p2.v - p1.v * p2.u;
  const float A1 = p2.v - p0.v, B1 = p0.u - p2.u, C1 = p2.u * p0.v - p2.v * p0.u;
  const float A2 = p0.v - p1.v, B2 = p1.u - p0.u, C2 = p0.u * p1.v - p0.v * p1.u;
  const bool own0 = owns_edge(A0, B0), own1 = owns_edge(A1, B1), own2 = owns_edge(A2, B2);

  for (int y = y0; y <= y1; ++y) {
    const float py = float(y) + 0.5f, px0 = float(x0) + 0.5f;
    float e0 = A0 * px0 + B0 * py + C0, e1 = A1 * px0 + B1 * py + C1, e2 = A2 * px0 + B2 * py + C2;
    size_t idx = size_t(y) * g.width + x0;
    for (int x = x0; x <= x1; ++x, ++idx, e0 += A0, e1 += A1, e2 += A2) {
      if (e0 < 0.0f || e1 < 0.0f || e2 < 0.0f) continue;
      if ((e0 == 0.0f && !own0) || (e1 == 0.0f && !own1) || (e2 == 0.0f && !own2)) continue;
      // Perspective-correct weights: screen weights divided by z, renormalized.
      const float w0 = e0 * p0.inv_z, w1 = e1 * p1.inv_z, w2 = e2 * p2.inv_z;
      const float sum = w0 + w1 + w2;
      const float z = (e0 + e1 + e2) / sum;  // = 1 / (sum_k (e_k / area) / z_k)
      if (!(z < g.depth[idx])) continue;
      g.depth[idx] = z;
      g.tri[idx] = face;
      // Weights of this triangle's corners -> barycentrics in the original face.
      const float inv = 1.0f / sum;
      g.bary[2 * idx] = (w0 * p0.b1 + w1 * p1.b1 + w2 * p2.b1) * inv;
      g.bary[2 * idx + 1] = (w0 * p0.b2 + w1 * p1.b2 + w2 * p2.b2) * inv;
    }
  }
}

// Pass 1: every triangle into the G-buffer; triangles crossing the near plane are clipped in
// camera space (Sutherland-Hodgman against z = near) and fanned.
void rasterize(GBuffer& g, const RenderMesh& mesh, const Camera& cam, const RenderOptions& opt,
               std::vector<Eigen::Vector3f>& cpos, std::vector<Eigen::Vector3f>& screen) {
  const size_t V = mesh.positions.size();
  cpos.resize(V);
  screen.resize(V);  // (u, v, 1/z)
  for (size_t i = 0; i < V; ++i) {
    cpos[i] = cam.to_camera(mesh.positions[i]);
    const float inv_z = 1.0f / cpos[i].z();
    screen[i] = {cam.fx * cpos[i].x() * inv_z + cam.cx, cam.fy * cpos[i].y() * inv_z + cam.cy,
                 inv_z};
  }
  const ScreenVertex corner_bary[3] = {{0, 0, 0, 0, 0}, {0, 0, 0, 1, 0}, {0, 0, 0, 0, 1}};
  const float near = opt.near;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3i& tri = mesh.faces[f];
    const float z0 = cpos[tri[0]].z(), z1 = cpos[tri[1]].z(), z2 = cpos[tri[2]].z();
    if (z0 > near && z1 > near && z2 > near) {
      const Eigen::Vector3f &a = screen[tri[0]], &b = screen[tri[1]], &c = screen[tri[2]];
      raster_triangle(g, {a.x(), a.y(), a.z(), 0.0f, 0.0f}, {b.x(), b.y(), b.z(), 1.0f, 0.0f},
                      {c.x(), c.y(), c.z(), 0.0f, 1.0f}, int(f), opt.cull_back_faces);
      continue;
    }
    if (!(z0 > near || z1 > near || z2 > near)) continue;  // wholly behind (or NaN)
    // Clip: polygon vertices carry camera position and barycentrics in the original face.
    struct ClipVertex {
      Eigen::Vector3f p;
      float b1, b2;
    };
    ClipVertex in[3], out[4];
    for (int k = 0; k < 3; ++k) in[k] = {cpos[tri[k]], corner_bary[k].b1, corner_bary[k].b2};
    int n = 0;
    for (int k = 0; k < 3; ++k) {
      const ClipVertex& a = in[k];
      const ClipVertex& b = in[(k + 1) % 3];
      const bool a_in = a.p.z() > near, b_in = b.p.z() > near;
      if (a_in) out[n++] = a;
      if (a_in != b_in) {
        const float t = (near - a.p.z()) / (b.p.z() - a.p.z());
        out[n++] = {a.p + t * (b.p - a.p), a.b1 + t * (b.b1 - a.b1), a.b2 + t * (b.b2 - a.b2)};
      }
    }
    ScreenVertex s[4];
    for (int k = 0; k < n; ++k) {
      const float inv_z = 1.0f / out[k].p.z();
      s[k] = {cam.fx * out[k].p.x() * inv_z + cam.cx, cam.fy * out[k].p.y() * inv_z + cam.cy, inv_z,
              out[k].b1, out[k].b2};
    }
    for (int k = 1; k + 1 < n; ++k)
      raster_triangle(g, s[0], s[k], s[k + 1], int(f), opt.cull_back_faces);
  }
}

// Bilinear texture lookup with wrap-around (glTF's default REPEAT sampler); returns RGB in [0, 1].
Eigen::Vector3f sample_texture(const cv::Mat& tex, const Eigen::Vector2f& uv) {
  const float x = uv.x() * float(tex.cols) - 0.5f, y = uv.y() * float(tex.rows) - 0.5f;
  const float fx = std::floor(x), fy = std::floor(y);
  const float tx = x - fx, ty = y - fy;
  auto wrap = [](int i, int n) { return ((i % n) + n) % n; };
  const int xa = wrap(int(fx), tex.cols), xb = wrap(int(fx) + 1, tex.cols);
  const int ya = wrap(int(fy), tex.rows), yb = wrap(int(fy) + 1, tex.rows);
  const cv::Vec3b *ra = tex.ptr<cv::Vec3b>(ya), *rb = tex.ptr<cv::Vec3b>(yb);
  Eigen::Vector3f rgb;
  for (int c = 0; c < 3; ++c) {
    const float top = ra[xa][c] * (1 - tx) + ra[xb][c] * tx;
    const float bottom = rb[xa][c] * (1 - tx) + rb[xb][c] * tx;
    rgb[c] = (top * (1 - ty) + bottom * ty) * (1.0f / 255.0f);
  }
  return rgb;
}

cv::Vec3b to_pixel(const Eigen::Vector3f& rgb) {
  auto byte = [](float v) { return uchar(std::clamp(v * 255.0f + 0.5f, 0.0f, 255.0f)); };
  return {byte(rgb.x()), byte(rgb.y()), byte(rgb.z())};
}

// Pass 2: one shading per covered pixel.
void shade(cv::Mat& rgb, cv::Mat& mask, const GBuffer& g, const RenderMesh& mesh, const Camera& cam,
           const RenderOptions& opt) {
  static const Material kGrey;
  const bool has_normals = !mesh.normals.empty(), has_uvs = !mesh.uvs.empty();
  const bool has_colors = !mesh.colors.empty(), has_face_materials = !mesh.face_materials.empty();
  const Eigen::Vector3f light = opt.light_direction.normalized();
  const Eigen::Vector3f eye = cam.position();
  for (int y = 0; y < g.height; ++y) {
    cv::Vec3b* row = rgb.ptr<cv::Vec3b>(y);
    uchar* mask_row = mask.ptr<uchar>(y);
    for (int x = 0; x < g.width; ++x) {
      const size_t idx = size_t(y) * g.width + x;
      const int f = g.tri[idx];
      mask_row[x] = f < 0 ? 0 : 255;
      if (f < 0) continue;
      const Eigen::Vector3i& tri = mesh.faces[f];
      const float b1 = g.bary[2 * idx], b2 = g.bary[2 * idx + 1], b0 = 1.0f - b1 - b2;
      const Material& mat = mesh.materials.empty()
                                ? kGrey
                                : mesh.materials[has_face_materials ? mesh.face_materials[f] : 0];
      Eigen::Vector3f color = mat.base_color;
      if (has_uvs && !mat.texture.empty()) {
        const Eigen::Vector2f uv =
            b0 * mesh.uvs[tri[0]] + b1 * mesh.uvs[tri[1]] + b2 * mesh.uvs[tri[2]];
        color = color.cwiseProduct(sample_texture(mat.texture, uv));
      }
      if (has_colors)
        color = color.cwiseProduct(b0 * mesh.colors[tri[0]] + b1 * mesh.colors[tri[1]] +
                                   b2 * mesh.colors[tri[2]]);
      if (opt.shading) {
        const Eigen::Vector3f &p0 = mesh.positions[tri[0]], &p1 = mesh.positions[tri[1]],
                              &p2 = mesh.positions[tri[2]];
        Eigen::Vector3f n =
            has_normals ? Eigen::Vector3f(b0 * mesh.normals[tri[0]] + b1 * mesh.normals[tri[1]] +
                                          b2 * mesh.normals[tri[2]])
                        : Eigen::Vector3f((p1 - p0).cross(p2 - p0));
        const Eigen::Vector3f p = b0 * p0 + b1 * p1 + b2 * p2;
        if (n.dot(eye - p) < 0.0f) n = -n;  // two-sided: light the side we see
        const float len = n.norm();
        const float lambert = len > 0.0f ? std::max(0.0f, n.dot(light) / len) : 0.0f;
        color *= opt.ambient + opt.diffuse * lambert;
      }
      row[x] = to_pixel(color);
    }
  }
}

}  // namespace

void check_mesh(const RenderMesh& mesh, const std::string& what) {
  const size_t V = mesh.positions.size(), F = mesh.faces.size();
  if (F == 0 || V == 0) throw InputError(what + ": nothing to render (mesh has no triangles)");
  auto per_vertex = [&](size_t n, const char* name) {
    if (n != 0 && n != V)
      throw InputError(what + ": " + name + " has " + std::to_string(n) + " entries for " +
                       std::to_string(V) + " vertices");
  };
  per_vertex(mesh.normals.size(), "normals");
  per_vertex(mesh.uvs.size(), "uvs");
  per_vertex(mesh.colors.size(), "colors");
  if (!mesh.face_materials.empty() && mesh.face_materials.size() != F)
    throw InputError(what + ": face_materials has " + std::to_string(mesh.face_materials.size()) +
                     " entries for " + std::to_string(F) + " faces");
  for (size_t f = 0; f < F; ++f) {
    for (int k = 0; k < 3; ++k)
      if (mesh.faces[f][k] < 0 || size_t(mesh.faces[f][k]) >= V)
        throw InputError(what + ": face " + std::to_string(f) + " vertex index " +
                         std::to_string(mesh.faces[f][k]) + " out of range (" + std::to_string(V) +
                         " vertices)");
    if (!mesh.face_materials.empty()) {
      const int m = mesh.face_materials[f];
      if (m < 0 || size_t(m) >= std::max<size_t>(1, mesh.materials.size()))
        throw InputError(what + ": face " + std::to_string(f) + " material " + std::to_string(m) +
                         " out of range");
    }
  }
  for (size_t m = 0; m < mesh.materials.size(); ++m) {
    const cv::Mat& t = mesh.materials[m].texture;
    if (!t.empty() && t.type() != CV_8UC3)
      throw InputError(what + ": material " + std::to_string(m) + " texture must be 8-bit RGB");
  }
}

const Frame& Rasterizer::render(const RenderMesh& mesh, const Camera& camera,
                                const RenderOptions& options) {
  const int s = std::max(1, options.supersample);
  const Camera cam = s > 1 ? camera.scaled(s) : camera;
  Frame& g = s > 1 ? samples_ : frame_;
  g.depth.create(cam.height, cam.width, CV_32F);
  g.depth.setTo(kInf);
  g.triangle.create(cam.height, cam.width, CV_32S);
  g.triangle.setTo(-1);
  g.barycentric.create(cam.height, cam.width, CV_32FC2);
  GBuffer view{cam.width, cam.height, g.depth.ptr<float>(), g.triangle.ptr<int>(),
               g.barycentric.ptr<float>()};
  rasterize(view, mesh, cam, options, camera_positions_, screen_positions_);

  g.rgb.create(cam.height, cam.width, CV_8UC3);
  if (options.background_image.empty())
    g.rgb.setTo(to_pixel(options.background));
  else
    cv::resize(options.background_image, g.rgb, g.rgb.size(), 0, 0, cv::INTER_AREA);
  g.mask.create(cam.height, cam.width, CV_8U);
  shade(g.rgb, g.mask, view, mesh, cam, options);
  if (s == 1) return frame_;

  // Colour and coverage are averaged over the k x k samples; depth, face and barycentrics are
  // those of the sample nearest each pixel's centre.
  const cv::Size out(camera.width, camera.height);
  cv::resize(g.rgb, frame_.rgb, out, 0, 0, cv::INTER_AREA);
  cv::resize(g.mask, frame_.mask, out, 0, 0, cv::INTER_AREA);
  cv::compare(frame_.mask, 128, frame_.mask, cv::CMP_GE);
  frame_.depth.create(out, CV_32F);
  frame_.triangle.create(out, CV_32S);
  frame_.barycentric.create(out, CV_32FC2);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      const int sy = y * s + s / 2, sx = x * s + s / 2;
      frame_.depth.at<float>(y, x) = g.depth.at<float>(sy, sx);
      frame_.triangle.at<int>(y, x) = g.triangle.at<int>(sy, sx);
      frame_.barycentric.at<cv::Vec2f>(y, x) = g.barycentric.at<cv::Vec2f>(sy, sx);
    }
  return frame_;
}

Frame render(const RenderMesh& mesh, const Camera& camera, const RenderOptions& options) {
  Rasterizer rasterizer;
  return rasterizer.render(mesh, camera, options);
}

}  // namespace skelmo::render
