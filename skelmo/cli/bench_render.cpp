// skelmo bench render [--asset FILE.glb]: renderer speed on one core. A textured, skinned mesh
// of about 10k triangles (the procedural worm, written as GLB, or the first clip of the given
// asset) is skinned and
// rendered frame by frame at each size; the multi-view + visibility pass is timed per mesh; and
// Blender (Workbench, headless) renders the same frames of the same file at the same size in the
// same run, when it is installed, for a per-frame ratio.
#include <opencv2/core.hpp>

#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "skelmo/asset/gltf_build.h"
#include "skelmo/asset/gltf_clip.h"
#include "skelmo/asset/gltf_export.h"
#include "skelmo/asset/gltf_import.h"
#include "skelmo/cli/commands.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/log.h"
#include "skelmo/core/machine.h"
#include "skelmo/core/run_dir.h"
#include "skelmo/core/stopwatch.h"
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

// Blender renders frames 0..frames-1 of the file's first clip with Workbench at `size`, from the
// front camera of the protocol, after the same normalization SkelMo applies.
const char* kBlenderScript = R"PY(
import bpy, sys, time, math
import numpy
if not hasattr(numpy, "bool"):
    numpy.bool = bool  # Debian 12: Blender 3.4's glTF importer still uses numpy.bool
glb, out, size, frames, scale, tx, ty, tz = sys.argv[sys.argv.index("--") + 1:]
size, frames, scale = int(size), int(frames), float(scale)
bpy.ops.wm.read_factory_settings(use_empty=True)
t0 = time.time()
bpy.ops.import_scene.gltf(filepath=glb)
scene = bpy.context.scene
roots = [o for o in scene.objects if o.parent is None]
pivot = bpy.data.objects.new("normalization", None)
scene.collection.objects.link(pivot)
for o in roots:
    o.parent = pivot
pivot.scale = (scale, scale, scale)
pivot.location = (float(tx), -float(tz), float(ty))  # glTF (x, y, z) -> Blender (x, -z, y)
scene.render.engine = "BLENDER_WORKBENCH"
scene.display.shading.color_type = "TEXTURE"  # textured, as SkelMo renders it
scene.render.resolution_x = scene.render.resolution_y = size
scene.render.resolution_percentage = 100
scene.render.image_settings.file_format = "PNG"
camera = bpy.data.cameras.new("front")
camera.sensor_fit = "VERTICAL"
camera.angle_y = math.radians(50)
cam = bpy.data.objects.new("front", camera)
scene.collection.objects.link(cam)
scene.camera = cam
cam.location = (0, -2, 0)  # glTF (0, 0, 2)
cam.rotation_euler = (math.pi / 2, 0, 0)
t1 = time.time()
for f in range(frames):
    scene.frame_set(scene.frame_start + f)
    scene.render.filepath = "%s/%04d.png" % (out, f)
    bpy.ops.render.render(write_still=True)
print("SKELMO_BLENDER load_s=%.4f render_s=%.4f frames=%d" % (t1 - t0, time.time() - t1, frames))
)PY";

struct BlenderTiming {
  bool ran = false;
  std::string note;
  double ms_per_frame = 0, load_s = 0;
};

BlenderTiming time_blender(const std::string& glb, const std::string& dir, int size, int frames,
                           const Normalization& n) {
  BlenderTiming t;
  if (std::system("command -v blender >/dev/null && command -v xvfb-run >/dev/null") != 0) {
    t.note = "blender or xvfb-run not installed (scripts/setup.sh --bench installs them)";
    return t;
  }
  const std::string script = dir + "/blender_render.py", out = dir + "/frames";
  create_directories_or_throw(out, "blender frames");
  write_file_atomic(script, kBlenderScript);
  char command[2048];
  std::snprintf(
      command, sizeof command,
      "xvfb-run -a blender -b --factory-startup --python '%s' -- '%s' '%s' %d %d %.9g %.9g "
      "%.9g %.9g 2>&1",
      script.c_str(), glb.c_str(), out.c_str(), size, frames, n.scale, n.translation.x(),
      n.translation.y(), n.translation.z());
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(command, "r"), ::pclose);
  char line[4096];
  double load = 0, render = 0;
  int count = 0;
  while (pipe && std::fgets(line, sizeof line, pipe.get()))
    if (std::sscanf(line, "SKELMO_BLENDER load_s=%lf render_s=%lf frames=%d", &load, &render,
                    &count) == 3) {
      t.ran = true;
      t.load_s = load;
      t.ms_per_frame = 1e3 * render / std::max(1, count);
    }
  if (!t.ran) t.note = "blender ran but printed no timing (see " + script + ")";
  return t;
}

void run_bench_render(const RenderBenchArgs& args) {
  const ResolvedConfig resolved = args.config.resolve();
  start_program(resolved.config);
  configure_threads(1);
  cv::setNumThreads(1);  // one core: the rasterizer is single-threaded, keep OpenCV so too
  auto logger = log::get("bench");

  // The same file is rendered by SkelMo and by Blender: the given asset, or the worm written as
  // GLB.
  Asset asset;
  Motion motion;
  std::string glb = args.asset;
  const RunDir dir = RunDir::create(resolved, "bench-render", command_line());
  if (!args.asset.empty()) {
    asset = import_gltf(args.asset, import_options(resolved.config.data));
    if (asset.clips.empty()) throw InputError(args.asset + ": has no clip to render");
    motion = sample_clip(asset, 0, float(resolved.config.data.fps));
  } else {
    const zoo::Character worm = zoo::worm(8, args.triangles);
    asset = make_asset("procedural worm", worm.skeleton, worm.mesh);
    motion = zoo::wave_motion(asset.skeleton, args.frames, float(resolved.config.data.fps));
    glb = dir.file("worm.glb");
    export_glb(asset, motion, glb);
  }
  const Skeleton& skeleton = asset.skeleton;
  const SkinnedMesh& mesh = asset.mesh;
  const std::string& source = asset.path;
  const int frames = std::min(args.frames, motion.frames);
  logger->info("{}: {} triangles, {} vertices, {} joints, {} frames, 1 thread", source,
               mesh.faces.size(), mesh.num_vertices(), skeleton.num_joints(), frames);

  // Joint globals per frame are the same for every size: computed once, outside the timing.
  std::vector<std::vector<Eigen::Matrix4f>> globals;
  for (int l = 0; l < frames; ++l) globals.push_back(global_transforms(skeleton, motion, l));
  render::RenderMesh posed = render::to_render_mesh(mesh);
  render::check_mesh(posed, source);

  nlohmann::json rows = nlohmann::json::array();
  std::ostringstream table;
  table << "| size | skin ms/frame | raster ms/frame | frames/s (raster) | frames/s (skin + "
           "raster) | "
           "Blender ms/frame | Blender / SkelMo |\n|---|---|---|---|---|---|---|\n";
  for (int size : args.sizes) {
    if (size < 1 || size > resolved.config.data.max_render_size)
      throw InputError("--sizes: " + std::to_string(size) +
                       " must be in [1, data.max_render_size]");
    const render::Camera camera = render::front_camera(size);
    render::Rasterizer rasterizer;
    double skin_s = 0, raster_s = 0;
    int rendered = 0;
    const auto start = Clock::now();
    while (seconds_since(start) < args.seconds || rendered < frames) {
      const int l = rendered % frames;
      auto t0 = Clock::now();
      render::pose(posed, mesh, globals[l]);
      auto t1 = Clock::now();
      rasterizer.render(posed, camera);
      skin_s += std::chrono::duration<double>(t1 - t0).count();
      raster_s += seconds_since(t1);
      ++rendered;
    }
    const double skin_ms = 1e3 * skin_s / rendered, raster_ms = 1e3 * raster_s / rendered;
    nlohmann::json row = {{"size", size},
                          {"frames_timed", rendered},
                          {"skin_ms_per_frame", skin_ms},
                          {"raster_ms_per_frame", raster_ms},
                          {"raster_fps", 1e3 / raster_ms},
                          {"skin_raster_fps", 1e3 / (skin_ms + raster_ms)}};
    std::string blender_cells = "| - | - |";
    if (args.blender) {
      const BlenderTiming b = time_blender(glb, dir.path() + "/blender-" + std::to_string(size),
                                           size, frames, asset.normalization);
      if (b.ran) {
        const double ratio = b.ms_per_frame / (skin_ms + raster_ms);
        row["blender_ms_per_frame"] = b.ms_per_frame;
        row["blender_load_s"] = b.load_s;
        row["blender_over_skelmo"] = ratio;
        char cells[64];
        std::snprintf(cells, sizeof cells, "| %.1f | %.0fx |", b.ms_per_frame, ratio);
        blender_cells = cells;
      } else {
        row["blender_note"] = b.note;
        logger->warn("Blender comparison skipped: {}", b.note);
      }
    }
    rows.push_back(row);
    char line[256];
    std::snprintf(line, sizeof line, "| %d | %.3f | %.3f | %.0f | %.0f ", size, skin_ms, raster_ms,
                  1e3 / raster_ms, 1e3 / (skin_ms + raster_ms));
    table << line << blender_cells << "\n";
  }

  // Multi-view + visibility of the rest mesh: data.views views at data.view_size.
  const render::RenderMesh rest = render::to_render_mesh(mesh);
  const auto cameras =
      render::orbit_cameras(int(resolved.config.data.views), int(resolved.config.data.view_size));
  int passes = 0;
  const auto start = Clock::now();
  while (seconds_since(start) < args.seconds || passes < 1) {
    render::render_views(rest, cameras);
    ++passes;
  }
  const double views_ms = 1e3 * seconds_since(start) / passes;
  char line[256];
  std::snprintf(line, sizeof line,
                "\nmulti-view + visibility: %zu views at %ldx%ld, %.2f ms per mesh\n",
                cameras.size(), long(resolved.config.data.view_size),
                long(resolved.config.data.view_size), views_ms);
  table << line;

  const nlohmann::json results = {{"benchmark", "render"},
                                  {"asset", source},
                                  {"triangles", mesh.faces.size()},
                                  {"vertices", mesh.num_vertices()},
                                  {"frames", frames},
                                  {"threads", 1},
                                  {"rows", rows},
                                  {"views", cameras.size()},
                                  {"view_size", resolved.config.data.view_size},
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
  command->add_option("--seconds", args->seconds, "time per size")->check(CLI::Range(0.0, 600.0));
  command->add_flag("!--no-blender", args->blender, "skip the Blender comparison");
  command->callback([args] { run_bench_render(*args); });
}

}  // namespace skelmo::cli
