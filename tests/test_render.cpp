#include <algorithm>
#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include <cmath>

#include "skelmo/core/error.h"
#include "skelmo/render/framing.h"
#include "skelmo/render/rasterizer.h"
#include "skelmo/render/views.h"

using namespace skelmo::render;
using Catch::Matchers::Contains;

namespace {

// A camera at the origin looking down +z (camera = world axes), 100x100, f = 100.
Camera axis_camera() {
  Camera cam;
  cam.width = cam.height = 100;
  cam.fx = cam.fy = 100;
  cam.cx = cam.cy = 50;
  return cam;
}

// An axis-aligned square facing axis_camera at depth z, as two triangles; it covers the pixels
// [50 - 100 half, 50 + 100 half)^2 (default [25, 75)^2).
RenderMesh square(float z, float half = 0.25f) {
  RenderMesh m;
  const float s = half * z;  // projects to 100 * half pixels from the centre
  m.positions = {{-s, -s, z}, {s, -s, z}, {s, s, z}, {-s, s, z}};
  m.faces = {{0, 2, 1}, {0, 3, 2}};  // counter-clockwise seen from the camera (at -z of the square)
  return m;
}

}  // namespace

TEST_CASE("a single triangle covers the pixels whose centres it contains, at its depth",
          "[render]") {
  RenderMesh m;
  m.positions = {{-0.5f, -0.5f, 2.0f},
                 {0.5f, -0.5f, 2.0f},
                 {-0.5f, 0.5f, 2.0f}};  // pixels (25,25) (75,25) (25,75)
  m.faces = {{0, 1, 2}};
  const Frame f = render(m, axis_camera());
  CHECK(f.triangle.at<int>(30, 30) == 0);
  CHECK(f.depth.at<float>(30, 30) == Approx(2.0f));
  CHECK(f.mask.at<uchar>(30, 30) == 255);
  CHECK(f.triangle.at<int>(70, 70) == -1);  // beyond the hypotenuse
  CHECK(std::isinf(f.depth.at<float>(70, 70)));
  CHECK(f.triangle.at<int>(24, 30) == -1);  // above the top edge
  CHECK(f.triangle.at<int>(25, 25) == 0);   // first pixel inside the corner
  const int covered = cv::countNonZero(f.mask);
  CHECK(std::abs(covered - 1250) <= 50);  // half of a 50 x 50 square
}

TEST_CASE("triangles sharing an edge cover each pixel exactly once", "[render]") {
  const Frame f = render(square(2.0f), axis_camera());
  CHECK(cv::countNonZero(f.mask) == 50 * 50);
  CHECK(cv::countNonZero(f.mask(cv::Rect(25, 25, 50, 50))) == 50 * 50);
  const int first = cv::countNonZero(f.triangle == 0), second = cv::countNonZero(f.triangle == 1);
  CHECK(first + second == 2500);  // the diagonal's pixel centres go to exactly one triangle
  CHECK(std::abs(first - second) <= 50);
}

TEST_CASE("UVs are interpolated perspective-correctly", "[render]") {
  // A quad receding in depth: its left edge at z = 1, its right edge at z = 4. The texture is a
  // horizontal ramp, so a pixel's red value tells the u it sampled.
  RenderMesh m;
  m.positions = {
      {-0.5f, -0.5f, 1.0f}, {2.0f, -2.0f, 4.0f}, {2.0f, 2.0f, 4.0f}, {-0.5f, 0.5f, 1.0f}};
  m.uvs = {{0.0f, 0.0f}, {1.0f, 0.0f}, {1.0f, 1.0f}, {0.0f, 1.0f}};
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  cv::Mat ramp(1, 256, CV_8UC3);
  for (int i = 0; i < 256; ++i) ramp.at<cv::Vec3b>(0, i) = {uchar(i), 0, 0};  // red = i
  m.materials = {{Eigen::Vector3f(1, 1, 1), ramp}};
  RenderOptions opt;
  opt.shading = false;
  const Frame f = render(m, axis_camera(), opt);
  // Along the row through the image centre: the ray at pixel x hits the quad where
  // x_world / z = (x + 0.5 - 50) / 100 on the line from (-0.5, 1) to (2, 4): x_w = -0.5 + 2.5 u, z
  // = 1 + 3 u.
  double max_error = 0.0, max_affine_gap = 0.0;
  for (int x = 5; x < 75; x += 5) {
    if (f.triangle.at<int>(50, x) < 0) continue;
    const double r = (x + 0.5 - 50.0) / 100.0;
    const double u_true = (0.5 + r) / (2.5 - 3.0 * r);  // solve -0.5 + 2.5u = r (1 + 3u)
    const double u_seen = (f.rgb.at<cv::Vec3b>(50, x)[0] + 0.5) / 256.0;
    // Affine (screen-space) interpolation would give u linear in x between the edge pixels.
    const double x_left = 50.0 - 50.0, x_right = 50.0 + 50.0;  // edges project to x = 0 and x = 100
    const double u_screen = ((x + 0.5) - x_left) / (x_right - x_left);
    max_error = std::max(max_error, std::abs(u_seen - u_true));
    max_affine_gap = std::max(max_affine_gap, std::abs(u_screen - u_true));
  }
  CHECK(max_error < 0.01);      // 8-bit ramp: about 1/256 is the resolution
  CHECK(max_affine_gap > 0.1);  // the test would catch affine interpolation
}

TEST_CASE("projection follows the pinhole formula of the front camera", "[render]") {
  const Camera cam = front_camera(256, 2.0f, 0.0f, 50.0f);
  const float f = 128.0f / std::tan(25.0f * float(M_PI) / 180.0f);
  CHECK(cam.fy == Approx(f));
  const Eigen::Vector2f p = cam.project({0.1f, 0.2f, 0.0f});  // right of and above the centre
  CHECK(p.x() == Approx(128.0f + f * 0.1f / 2.0f));
  CHECK(p.y() == Approx(128.0f - f * 0.2f / 2.0f));
  CHECK((cam.position() - Eigen::Vector3f(0, 0, 2)).norm() < 1e-6f);
  CHECK_THAT(cam.to_json(), Contains("\"world_to_camera\""));
  // A dataset's record reads back as the camera it was written from.
  const Camera tilted = Camera::look_at({0.3f, 0.4f, 2.1f}, {0, 0.1f, 0}, {0, 1, 0}, 41, 96, 64);
  const Camera read = Camera::from_json(tilted.to_json(), "zoo-7");
  CHECK(read.width == 96);
  CHECK(read.height == 64);
  CHECK((read.project({0.2f, -0.1f, 0.3f}) - tilted.project({0.2f, -0.1f, 0.3f})).norm() < 1e-4f);
  CHECK_THROWS_WITH(Camera::from_json("{\"width\": 4}", "zoo-7"),
                    Contains("zoo-7: camera:") && Contains("height"));
  CHECK_THROWS_AS(Camera::look_at({0, 0, 2}, {0, 0, 0}, {0, 0, 1}, 50, 64, 64), skelmo::InputError);
}

TEST_CASE("the framed front camera fits the rest joints inside the frame with the margin",
          "[render]") {
  // A tall thin rig and a long one seen end-on: the farthest joint from the vertical axis, or
  // the highest, lands at 1 / kFrameMargin of the half frame when turned side-on, whatever the
  // proportions; turned about the vertical axis by any angle, every joint stays in frame.
  for (const std::vector<Eigen::Vector3f>& joints :
       {std::vector<Eigen::Vector3f>{{0, -0.5f, 0}, {0.05f, 0.45f, 0}, {0, 0, 0.3f}},
        std::vector<Eigen::Vector3f>{{-0.1f, 0, 0.5f}, {0.1f, 0.02f, -0.5f}, {0, 0.1f, 0}}}) {
    const int size = 200;
    const Camera cam = front_camera(size, 2.0f, 0.0f, framed_fov_degrees(joints, 2.0f));
    float widest = 0;  // pixels from the image centre, at the origin's depth
    for (const Eigen::Vector3f& p : joints) {
      const Eigen::Vector2f u = cam.project({std::hypot(p.x(), p.z()), p.y(), 0.0f});
      widest = std::max({widest, std::abs(u.x() - 100.0f), std::abs(u.y() - 100.0f)});
    }
    CHECK(widest == Approx(100.0f / kFrameMargin).epsilon(1e-4));
    float farthest = 0;  // over turns, in pixels from the centre
    for (int degrees = 0; degrees < 360; degrees += 5) {
      const Eigen::Matrix3f turn =
          Eigen::AngleAxisf(float(degrees) * float(M_PI) / 180.0f, Eigen::Vector3f::UnitY())
              .toRotationMatrix();
      for (const Eigen::Vector3f& p : joints) {
        const Eigen::Vector2f u = cam.project(turn * p);
        farthest = std::max({farthest, std::abs(u.x() - 100.0f), std::abs(u.y() - 100.0f)});
      }
    }
    CHECK(farthest < 100.0f);
  }
  // A point-like rig still gets a finite field of view.
  CHECK(framed_fov_degrees({{0, 0, 0}}, 2.0f) > 0.0f);
  CHECK(frame_half_extent({{0, 0, 0}}) == Approx(kMinFrameHalfExtent));
}

TEST_CASE("an occluded vertex is invisible and an exposed one visible", "[render]") {
  RenderMesh m = square(1.0f, 0.2f);     // front square, pixels [30, 70)^2
  RenderMesh back = square(3.0f, 0.4f);  // back square, pixels [10, 90)^2
  const int offset = int(m.positions.size());
  for (auto& p : back.positions) m.positions.push_back(p);
  for (auto& t : back.faces) m.faces.push_back(t + Eigen::Vector3i::Constant(offset));
  m.positions.push_back({0.0f, 0.0f, 3.0f});  // a vertex of the back plane hidden behind the front
  const ViewSet views = render_views(m, {axis_camera()});
  const size_t V = m.positions.size();
  REQUIRE(views.visible.size() == V);
  CHECK(views.visible[0] == 1);       // front corner
  CHECK(views.visible[offset] == 1);  // back corner, outside the front square
  CHECK(views.visible[V - 1] == 0);   // hidden centre of the back plane
  // Projections use grid_sample coordinates: the image centre is (0, 0).
  CHECK(views.projections[(V - 1) * 2] == Approx(0.0f).margin(1e-6));
  CHECK(views.projections[0] == Approx(2.0f * 30.0f / 100.0f - 1.0f));
}

TEST_CASE("triangles crossing the near plane are clipped, not dropped or crashed", "[render]") {
  RenderMesh m;
  m.positions = {
      {-1.0f, 0.2f, -1.0f}, {1.0f, 0.2f, -1.0f}, {0.0f, 0.2f, 3.0f}};  // a floor under the camera
  m.faces = {{0, 1, 2}};
  const Frame f = render(m, axis_camera());
  CHECK(cv::countNonZero(f.mask) > 100);
  double min_depth = 0;
  cv::minMaxLoc(f.depth, &min_depth);
  CHECK(min_depth >= 0.01);
  RenderMesh behind;
  behind.positions = {{-1, -1, -2}, {1, -1, -2}, {0, 1, -2}};
  behind.faces = {{0, 1, 2}};
  CHECK(cv::countNonZero(render(behind, axis_camera()).mask) == 0);
}

TEST_CASE("back faces are drawn two-sided unless culled", "[render]") {
  RenderMesh m = square(2.0f);
  RenderOptions cull;
  cull.cull_back_faces = true;
  CHECK(cv::countNonZero(render(m, axis_camera(), cull).mask) == 2500);
  for (auto& t : m.faces) std::swap(t[1], t[2]);  // now facing away
  CHECK(cv::countNonZero(render(m, axis_camera()).mask) == 2500);
  CHECK(cv::countNonZero(render(m, axis_camera(), cull).mask) == 0);
}

TEST_CASE("rendering is deterministic and supersampling keeps coverage", "[render]") {
  RenderMesh m = square(2.0f);
  m.colors = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}};
  const Frame a = render(m, axis_camera()), b = render(m, axis_camera());
  CHECK(cv::norm(a.rgb, b.rgb, cv::NORM_INF) == 0);
  CHECK(cv::norm(a.depth, b.depth, cv::NORM_INF) == 0);
  RenderOptions opt;
  opt.supersample = 3;
  const Frame s = render(m, axis_camera(), opt);
  CHECK(s.rgb.size() == a.rgb.size());
  CHECK(std::abs(cv::countNonZero(s.mask) - 2500) <= 100);
  CHECK(s.rgb.at<cv::Vec3b>(0, 0) == cv::Vec3b(255, 255, 255));  // background
}

TEST_CASE("a mesh that cannot be drawn is a clear input error", "[render]") {
  RenderMesh empty;
  CHECK_THROWS_WITH(check_mesh(empty, "a.glb"), Contains("a.glb: nothing to render"));
  RenderMesh m = square(2.0f);
  m.faces.push_back({0, 1, 9});
  CHECK_THROWS_WITH(check_mesh(m), Contains("face 2 vertex index 9 out of range (4 vertices)"));
  m = square(2.0f);
  m.uvs = {{0, 0}};
  CHECK_THROWS_WITH(check_mesh(m), Contains("uvs has 1 entries for 4 vertices"));
}

// ---- skinned rendering and driving videos ----

#include <sys/resource.h>

#include <csignal>
#include <opencv2/videoio.hpp>

#include <fstream>

#include "helpers.h"
#include "skelmo/asset/gltf_build.h"
#include "skelmo/asset/motion.h"
#include "skelmo/render/blender.h"
#include "skelmo/render/preview.h"
#include "skelmo/render/skinned.h"
#include "skelmo/render/video.h"

namespace {

// A 2-joint vertical chain (root at y = -0.25, second joint at y = 0.25) skinning a box column:
// vertices below y = 0 follow the root, the others the second joint.
struct Column {
  skelmo::Skeleton skeleton;
  skelmo::SkinnedMesh mesh;
  Column() {
    skeleton.names = {"root", "top"};
    skeleton.parents = {-1, 0};
    skeleton.rest_local.resize(2);
    skeleton.rest_local[0].translation = {0.0f, -0.25f, 0.0f};
    skeleton.rest_local[1].translation = {0.0f, 0.5f, 0.0f};
    for (int level = 0; level < 3; ++level)
      for (int corner = 0; corner < 4; ++corner) {
        const float x = (corner == 1 || corner == 2) ? 0.1f : -0.1f;
        const float z = corner >= 2 ? 0.1f : -0.1f;
        mesh.vertices.push_back({x, -0.5f + 0.5f * level, z});
        mesh.add_influences({{level == 0 ? 0 : 1, 1.0f}});
      }
    for (int level = 0; level < 2; ++level)
      for (int side = 0; side < 4; ++side) {
        const int a = level * 4 + side, b = level * 4 + (side + 1) % 4;
        mesh.faces.push_back({a, b, b + 4});
        mesh.faces.push_back({a, b + 4, a + 4});
      }
    mesh.face_materials.assign(mesh.faces.size(), 0);
    mesh.materials.resize(1);
    mesh.bind_to_rest(skeleton.rest_global());
  }
};

}  // namespace

TEST_CASE("skinning with the rest motion reproduces the rest mesh", "[render]") {
  const Column c;
  const skelmo::Motion rest = skelmo::Motion::rest(c.skeleton, 1, 24);
  RenderMesh posed = to_render_mesh(c.mesh);
  pose(posed, c.mesh, skelmo::global_transforms(c.skeleton, rest, 0));
  REQUIRE(posed.positions.size() == c.mesh.vertices.size());
  for (size_t v = 0; v < posed.positions.size(); ++v)
    CHECK((posed.positions[v] - c.mesh.vertices[v]).norm() < 1e-5f);
  // Bending the top joint moves only the vertices it skins.
  skelmo::Motion bent = rest;
  bent.rotation(0, 1) = Eigen::AngleAxisf(float(M_PI) / 2, Eigen::Vector3f::UnitZ());
  pose(posed, c.mesh, skelmo::global_transforms(c.skeleton, bent, 0));
  CHECK((posed.positions[0] - c.mesh.vertices[0]).norm() < 1e-5f);
  CHECK((posed.positions[11] - c.mesh.vertices[11]).norm() > 0.1f);
}

TEST_CASE("a driving video has the motion's frames, its joints and a camera", "[render]") {
  const Column c;
  skelmo::Motion motion = skelmo::Motion::rest(c.skeleton, 12, 24);
  for (int l = 0; l < 12; ++l)
    motion.rotation(l, 1) = Eigen::AngleAxisf(0.1f * l, Eigen::Vector3f::UnitZ());
  VideoOptions options;
  options.size = 64;
  options.frames = 8;
  const Video video = render_video(c.mesh, c.skeleton, motion, options);
  REQUIRE(video.frames.size() == 8);
  CHECK(video.joints.frames == 8);
  CHECK(video.joints.joints == 2);
  CHECK(video.frames[0].size() == cv::Size(64, 64));
  CHECK(cv::norm(video.frames[0], video.frames[7], cv::NORM_L1) > 0);  // it moves
  // The character is in frame and centred: the first frame's covered pixels straddle the centre.
  cv::Mat grey;
  cv::extractChannel(video.frames[0], grey, 0);
  CHECK(grey.at<uchar>(32, 32) < 250);

  skelmo::test::TempDir dir;
  write_video(dir.path("v"), video, c.skeleton, skelmo::Normalization{});
  cv::VideoCapture capture(dir.path("v/video.mp4"));
  REQUIRE(capture.isOpened());
  CHECK(int(capture.get(cv::CAP_PROP_FRAME_COUNT)) == 8);
  for (const char* file : {"v/camera.json", "v/joints.json", "v/frames/0007.png", "v/preview.mp4"})
    CHECK(std::filesystem::exists(dir.path(file)));
  // video.mp4, camera.json, joints.json, preview.mp4, frames/: no temporary files left.
  CHECK(std::distance(std::filesystem::directory_iterator(dir.path("v")), {}) == 5);
}

TEST_CASE("driving videos refuse zero frames, bad sizes and unwritable folders", "[render]") {
  const Column c;
  const skelmo::Motion motion = skelmo::Motion::rest(c.skeleton, 4, 24);
  VideoOptions options;
  options.frames = 0;
  CHECK_THROWS_WITH(render_video(c.mesh, c.skeleton, motion, options),
                    Contains("no frames to render"));
  options.frames = 4;
  options.size = 0;
  CHECK_THROWS_WITH(render_video(c.mesh, c.skeleton, motion, options),
                    Contains("size 0 must be in [1, 4096]"));
  options.size = 600;
  CHECK_THROWS_WITH(render_video(c.mesh, c.skeleton, motion, options, 512), Contains("size 600"));
  skelmo::SkinnedMesh empty = c.mesh;
  empty.faces.clear();
  empty.face_materials.clear();
  options.size = 32;
  CHECK_THROWS_WITH(render_video(empty, c.skeleton, motion, options),
                    Contains("nothing to render"));

  skelmo::test::TempDir dir;
  const Video video = render_video(c.mesh, c.skeleton, motion, options);
  const auto file = dir.write("file", "x");
  CHECK_THROWS_AS(write_video(file + "/out", video, c.skeleton, skelmo::Normalization{}),
                  skelmo::InputError);
}

TEST_CASE("previews compose columns and sheets", "[render]") {
  const cv::Mat a(32, 32, CV_8UC3, cv::Scalar(255, 0, 0)),
      b(64, 64, CV_8UC3, cv::Scalar(0, 255, 0));
  const auto frames = side_by_side({{a, a, a}, {b}});
  REQUIRE(frames.size() == 3);
  CHECK(frames[2].size() == cv::Size(64, 32));
  CHECK(frames[2].at<cv::Vec3b>(16, 48) == cv::Vec3b(0, 255, 0));  // the short column repeats
  const cv::Mat sheet = contact_sheet({a, b, a}, 2, 16, {"x", "y", "z"});
  CHECK(sheet.size() == cv::Size(32, 32));
  CHECK(sheet.at<cv::Vec3b>(24, 24) == cv::Vec3b(255, 255, 255));  // the empty fourth cell
  CHECK_THROWS_AS(contact_sheet({}, 2, 16), skelmo::InputError);
}

TEST_CASE("write_mp4 on a full disk: an error naming the file, nothing renamed into place",
          "[render][faults]") {
  skelmo::test::TempDir dir;
  std::vector<cv::Mat> frames;
  cv::RNG rng(7);
  for (int l = 0; l < 24; ++l) {  // noise: about 100 KB a frame, far over the limit below
    cv::Mat frame(256, 256, CV_8UC3);
    rng.fill(frame, cv::RNG::UNIFORM, 0, 256);
    frames.push_back(frame);
  }
  rlimit saved{};
  REQUIRE(::getrlimit(RLIMIT_FSIZE, &saved) == 0);
  const auto handler = std::signal(SIGXFSZ, SIG_IGN);  // a write past the limit fails (EFBIG)
  rlimit limited = saved;
  limited.rlim_cur = 64 * 1024;
  REQUIRE(::setrlimit(RLIMIT_FSIZE, &limited) == 0);
  const std::string path = dir.path("full.mp4");
  bool refused = false;
  try {
    skelmo::render::write_mp4(path, frames, 24);
  } catch (const skelmo::InputError& e) {
    refused = std::string(e.what()).find("full.mp4: write failed") != std::string::npos;
  }
  ::setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, handler);
  CHECK(refused);
  CHECK(std::filesystem::is_empty(dir.path()));  // neither the file nor a temporary
  skelmo::render::write_mp4(path, frames, 24);   // the limit lifted: the same call succeeds
  CHECK(cv::VideoCapture(path).get(cv::CAP_PROP_FRAME_COUNT) == 24);
}

TEST_CASE("Blender draws the same silhouette through the same raised camera (without: skipped)",
          "[render][blender]") {
  if (!blender_installed()) {
    WARN("blender or xvfb-run not installed (scripts/setup.sh --bench): skipped");
    return;
  }
  const Column c;
  skelmo::Motion motion = skelmo::Motion::rest(c.skeleton, 2, 24);
  for (int l = 0; l < 2; ++l)  // the top bent sideways: a silhouette that shows a wrong camera
    motion.rotation(l, 1) = Eigen::AngleAxisf(0.6f, Eigen::Vector3f(0.0f, 0.3f, 1.0f).normalized());
  VideoOptions options;
  options.size = 64;
  options.frames = 2;
  options.distance = 1.6f;
  options.elevation_degrees = 25;
  options.fov_y_degrees = 40;
  const Video ours = render_video(c.mesh, c.skeleton, motion, options);
  const Eigen::Vector3f eye = ours.cameras[0].position();
  CHECK(eye.y() == Approx(1.6 * std::sin(25 * M_PI / 180)).margin(1e-5));
  CHECK(eye.z() == Approx(1.6 * std::cos(25 * M_PI / 180)).margin(1e-5));

  skelmo::test::TempDir dir;
  const auto glb = skelmo::build_glb("column", c.skeleton, c.mesh, {{"bent", motion}});
  std::ofstream(dir.path("column.glb"), std::ios::binary)
      .write(reinterpret_cast<const char*>(glb.data()), std::streamsize(glb.size()));
  BlenderCamera camera;
  camera.eye = eye;
  camera.fov_y_degrees = 40;
  const BlenderRender r = render_with_blender(dir.path("column.glb"), dir.path("frames"), 64, 2,
                                              skelmo::Normalization{}, camera);
  REQUIRE(r.ran);
  const auto frames = read_blender_frames(dir.path("frames"), 2);
  // Covered pixels: ours differ from the white backdrop, Blender's from its corner's colour.
  auto covered = [](const cv::Mat& rgb, const cv::Vec3b& backdrop) {
    cv::Mat diff, mask;
    cv::absdiff(rgb, cv::Scalar(backdrop[0], backdrop[1], backdrop[2]), diff);
    cv::transform(diff, mask, cv::Matx13f(1, 1, 1));
    return mask > 20;
  };
  for (int l = 0; l < 2; ++l) {
    const cv::Mat a = covered(ours.frames[size_t(l)], {255, 255, 255});
    const cv::Mat b = covered(frames[size_t(l)], frames[size_t(l)].at<cv::Vec3b>(0, 0));
    const double both = cv::countNonZero(a & b), either = cv::countNonZero(a | b);
    INFO("frame " << l << ": " << cv::countNonZero(a) << " px ours, " << cv::countNonZero(b)
                  << " Blender's");
    CHECK(cv::countNonZero(a) > 100);
    CHECK(both / either > 0.85);
  }
  // A camera moved sideways draws another silhouette: the test can tell cameras apart.
  camera.eye = Eigen::AngleAxisf(0.5f, Eigen::Vector3f::UnitY()) * eye;
  REQUIRE(render_with_blender(dir.path("column.glb"), dir.path("moved"), 64, 1,
                              skelmo::Normalization{}, camera)
              .ran);
  const cv::Mat moved = read_blender_frames(dir.path("moved"), 1)[0];
  const cv::Mat a = covered(ours.frames[0], {255, 255, 255}),
                b = covered(moved, moved.at<cv::Vec3b>(0, 0));
  CHECK(double(cv::countNonZero(a & b)) / cv::countNonZero(a | b) < 0.85);
}
