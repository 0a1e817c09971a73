// skelmo bench render [--asset FILE.glb]: renderer speed on one core. A textured, skinned mesh
// of about 10k triangles (the procedural worm, written as GLB, or the first clip of the given
// asset) is skinned and rendered frame by frame at each size; the multi-view + visibility pass is
// timed per mesh; and Blender (Workbench, headless, scripts/blender_render.py) renders the
// same frames of the same file at the same size in the same run, when it is installed, for a
// per-frame ratio.
#include <opencv2/core.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "skelmo/asset/gltf_build.h"
#include "skelmo/asset/gltf_clip.h"
#include "skelmo/asset/gltf_export.h"
#include "skelmo/asset/import.h"
#include "skelmo/cli/commands.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/log.h"
#include "skelmo/core/machine.h"
#include "skelmo/core/run_dir.h"
#include "skelmo/core/stopwatch.h"
#include "skelmo/render/blender.h"
#include "skelmo/render/skinned.h"
#include "skelmo/render/views.h"
#include "skelmo/zoo/character.h"

namespace skelmo::cli {
namespace {

struct RenderBenchArgs {
  ConfigOptions config;
  std::string asset;
  std::vector<int> sizes = {128, 256};
  int frames = 40, triangles = 10000;
  double seconds = 1.0;
  bool blender = true;
};

// Joint globals of each frame, [L] of [J] 4x4.
using ClipGlobals = std::vector<std::vector<Eigen::Matrix4f>>;

// The clip both renderers draw: the given asset's first clip, or the procedural worm's wave,
// written as GLB so that Blender reads the same file.
struct BenchClip {
  Asset asset;
  Motion motion;
  std::string glb;  // the file Blender opens
  int frames = 0;   // min(--frames, the clip's frames)
};

BenchClip load_clip(const RenderBenchArgs& args, const Config& config, const RunDir& dir) {
  BenchClip clip;
  clip.glb = args.asset;
  if (!args.asset.empty()) {
    clip.asset = import_asset(args.asset, import_options(config.data));
    if (clip.asset.clips.empty()) throw InputError(args.asset + ": has no clip to render");
    clip.motion = sample_clip(clip.asset, 0, float(config.data.fps));
    const std::string ext = std::filesystem::path(args.asset).extension().string();
    if (ext != ".glb" && ext != ".gltf") {  // Blender's timing opens a GLB of it
      clip.glb = dir.file("asset.glb");
      export_glb(clip.asset, clip.motion, clip.glb);
    }
  } else {
    const zoo::Character worm = zoo::worm(8, args.triangles);
    clip.asset = make_asset("procedural worm", worm.skeleton, worm.mesh);
    clip.motion = zoo::wave_motion(clip.asset.skeleton, args.frames, float(config.data.fps));
    clip.glb = dir.file("worm.glb");
    export_glb(clip.asset, clip.motion, clip.glb);
  }
  clip.frames = std::min(args.frames, clip.motion.frames);
  return clip;
}

// SkelMo's time per frame at one size, skinning and rasterizing apart.
struct SkelmoTiming {
  int frames_timed = 0;
  double skin_ms = 0, raster_ms = 0;
  double frame_ms() const { return skin_ms + raster_ms; }
};

// Poses `posed` from `mesh` with each frame's globals ([L] of [J]) and rasterizes it, cycling
// through the clip until `seconds` have passed and every frame was drawn at least once.
SkelmoTiming time_skelmo(render::RenderMesh& posed, const SkinnedMesh& mesh,
                         const ClipGlobals& globals, int size, double seconds) {
  const int frames = int(globals.size());
  const render::Camera camera = render::front_camera(size);
  render::Rasterizer rasterizer;
  double skin_s = 0, raster_s = 0;
  int rendered = 0;
  const auto start = Clock::now();
  while (seconds_since(start) < seconds || rendered < frames) {
    const int l = rendered % frames;
    auto t0 = Clock::now();
    render::pose(posed, mesh, globals[l]);
    auto t1 = Clock::now();
    rasterizer.render(posed, camera);
    skin_s += std::chrono::duration<double>(t1 - t0).count();
    raster_s += seconds_since(t1);
    ++rendered;
  }
  return {rendered, 1e3 * skin_s / rendered, 1e3 * raster_s / rendered};
}

constexpr const char* kTableHeader =
    "| size | skin ms/frame | raster ms/frame | frames/s (raster) | frames/s (skin + raster) | "
    "Blender ms/frame | Blender / SkelMo |\n|---|---|---|---|---|---|---|\n";

// One size's row of results.json and of the table: SkelMo's figures, then Blender's (timed here
// on the same file) or why there are none.
struct SizeRow {
  nlohmann::json json;
  std::string markdown;  // one line
};

SizeRow size_row(const RenderBenchArgs& args, const BenchClip& clip, const RunDir& dir, int size,
                 const SkelmoTiming& s) {
  SizeRow row;
  row.json = {{"size", size},
              {"frames_timed", s.frames_timed},
              {"skin_ms_per_frame", s.skin_ms},
              {"raster_ms_per_frame", s.raster_ms},
              {"raster_fps", 1e3 / s.raster_ms},
              {"skin_raster_fps", 1e3 / s.frame_ms()}};
  std::string blender_cells = "| - | - |";
  if (args.blender) {
    const render::BlenderRender b = render::render_with_blender(
        clip.glb, dir.path() + "/blender-" + std::to_string(size) + "/frames", size, clip.frames,
        clip.asset.normalization);
    if (b.ran) {
      const double ms_per_frame = 1e3 * b.render_s / std::max(1, b.frames);
      const double ratio = ms_per_frame / s.frame_ms();
      row.json["blender_ms_per_frame"] = ms_per_frame;
      row.json["blender_load_s"] = b.load_s;
      row.json["blender_over_skelmo"] = ratio;
      char cells[64];
      std::snprintf(cells, sizeof cells, "| %.1f | %.0fx |", ms_per_frame, ratio);
      blender_cells = cells;
    } else {
      row.json["blender_note"] = b.note;
      log::get("bench")->warn("Blender comparison skipped: {}", b.note);
    }
  }
  char line[256];
  std::snprintf(line, sizeof line, "| %d | %.3f | %.3f | %.0f | %.0f ", size, s.skin_ms,
                s.raster_ms, 1e3 / s.raster_ms, 1e3 / s.frame_ms());
  row.markdown = line + blender_cells + "\n";
  return row;
}

// Multi-view + visibility of the rest mesh from `cameras`: ms per mesh, the mean over at least
// `seconds` and one pass.
double time_views(const SkinnedMesh& mesh, const std::vector<render::Camera>& cameras,
                  double seconds) {
  const render::RenderMesh rest = render::to_render_mesh(mesh);
  int passes = 0;
  const auto start = Clock::now();
  while (seconds_since(start) < seconds || passes < 1) {
    render::render_views(rest, cameras);
    ++passes;
  }
  return 1e3 * seconds_since(start) / passes;
}

void run_bench_render(const RenderBenchArgs& args) {
  const ResolvedConfig resolved = args.config.resolve();
  const DataConfig& data = resolved.config.data;
  start_program(resolved.config);
  configure_threads(1);
  cv::setNumThreads(1);  // one core: the rasterizer is single-threaded, keep OpenCV so too
  auto logger = log::get("bench");
  for (int size : args.sizes)  // before any timing, so a bad size costs nothing
    if (size < 1 || size > data.max_render_size)
      throw InputError("--sizes: " + std::to_string(size) +
                       " must be in [1, data.max_render_size]");

  const RunDir dir = RunDir::create(resolved, "bench-render", command_line());
  const BenchClip clip = load_clip(args, resolved.config, dir);
  const SkinnedMesh& mesh = clip.asset.mesh;
  const std::string& source = clip.asset.path;
  logger->info("{}: {} triangles, {} vertices, {} joints, {} frames, 1 thread", source,
               mesh.faces.size(), mesh.num_vertices(), clip.asset.skeleton.num_joints(),
               clip.frames);

  // Joint globals per frame are the same for every size: computed once, outside the timing.
  ClipGlobals globals;
  for (int l = 0; l < clip.frames; ++l)
    globals.push_back(global_transforms(clip.asset.skeleton, clip.motion, l));
  render::RenderMesh posed = render::to_render_mesh(mesh);
  render::check_mesh(posed, source);

  nlohmann::json rows = nlohmann::json::array();
  std::ostringstream table;
  table << kTableHeader;
  for (int size : args.sizes) {
    const SizeRow row =
        size_row(args, clip, dir, size, time_skelmo(posed, mesh, globals, size, args.seconds));
    rows.push_back(row.json);
    table << row.markdown;
  }

  const auto cameras = render::orbit_cameras(int(data.views), int(data.view_size));
  const double views_ms = time_views(mesh, cameras, args.seconds);
  char line[256];
  std::snprintf(line, sizeof line,
                "\nmulti-view + visibility: %zu views at %ldx%ld, %.2f ms per mesh\n",
                cameras.size(), long(data.view_size), long(data.view_size), views_ms);
  table << line;

  const nlohmann::json results = {{"benchmark", "render"},
                                  {"asset", source},
                                  {"triangles", mesh.faces.size()},
                                  {"vertices", mesh.num_vertices()},
                                  {"frames", clip.frames},
                                  {"threads", 1},
                                  {"rows", rows},
                                  {"views", cameras.size()},
                                  {"view_size", data.view_size},
                                  {"views_ms_per_mesh", views_ms}};
  write_file_atomic(dir.file("results.json"), results.dump(2) + "\n");
  write_file_atomic(dir.file("results.md"), table.str());
  std::printf("%s", table.str().c_str());
  logger->info("results in {}", dir.file("results.json"));
}

}  // namespace

void add_bench_render_command(CLI::App& bench) {
  auto* command = bench.add_subcommand("render", "renderer frames/s on one core, and Blender's");
  auto args = std::make_shared<RenderBenchArgs>();
  args->config.add_to(command);
  command->add_option("--asset", args->asset,
                      "a rigged .glb to render (default: a procedural worm)");
  command->add_option("--sizes", args->sizes, "frame sides")->delimiter(',');
  command->add_option("--frames", args->frames, "frames of the clip")->check(CLI::Range(1, 10000));
  command->add_option("--triangles", args->triangles, "triangles of the procedural worm")
      ->check(CLI::Range(100, 10000000));
  command->add_option("--seconds", args->seconds, "time per size")->check(finite_range(0.0, 600.0));
  command->add_flag("!--no-blender", args->blender, "skip the Blender comparison");
  command->callback([args] { run_bench_render(*args); });
}

}  // namespace skelmo::cli
