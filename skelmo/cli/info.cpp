// skelmo info ASSET [--json] [--anim CLIP --fps N --joints-out FILE.json]: what SkelMo sees in a
// rigged asset (joints, clips, mesh, texture, normalization), and a clip's joint positions.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "skelmo/asset/bvh.h"
#include "skelmo/asset/gltf_clip.h"
#include "skelmo/asset/gltf_export.h"
#include "skelmo/asset/import.h"
#include "skelmo/asset/joints_json.h"
#include "skelmo/cli/commands.h"
#include "skelmo/core/error.h"
#include "skelmo/model/cost.h"

namespace skelmo::cli {
namespace {

struct InfoArgs {
  ConfigOptions config;
  std::string asset, anim, joints_out, glb_out, bvh_out;
  float fps = 0, yaw = 0;
  bool json = false, model = false;
};

// Parameters and FLOPs per forward of config.model at the config's data sizes.
void print_model(const Config& config, bool json) {
  const model::ModelSummary m = model::describe_model(config);
  const auto& d = m.dims;
  nlohmann::json parts = nlohmann::json::object();
  for (const auto& p : m.cost.parts) parts[p.name] = p.flops;
  const nlohmann::json j = {{"parameters", m.parameters},
                            {"trainable", m.trainable},
                            {"dims", model::to_json(d)},
                            {"forward_flops", m.cost.total()},
                            {"parts", parts}};
  if (json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("model: %ld parameters (%ld trainable)\n", long(m.parameters), long(m.trainable));
  std::printf(
      "forward at B=%ld L=%ld J=%ld, %ldx%ld frames, %ld views of %ldx%ld, V=%ld: %.3f GFLOP\n",
      long(d.batch), long(d.frames), long(d.joints), long(d.image), long(d.image), long(d.views),
      long(d.view_size), long(d.view_size), long(d.vertices), m.cost.total() * 1e-9);
  for (const auto& p : m.cost.parts)
    std::printf("  %-20s %8.3f GFLOP %5.1f%%\n", p.name.c_str(), p.flops * 1e-9,
                100.0 * p.flops / m.cost.total());
}

nlohmann::json describe(const Asset& a, float fps) {
  nlohmann::json j;
  j["file"] = a.path;
  j["joints"] = {{"count", a.skeleton.num_joints()},
                 {"names", a.skeleton.names},
                 {"parents", a.skeleton.parents},
                 {"depth", tree_depth(a.skeleton)}};
  auto clips = nlohmann::json::array();
  for (const auto& c : a.clips)
    clips.push_back({{"index", c.index},
                     {"name", c.name},
                     {"duration", c.duration},
                     {"keyframes", c.keyframes},
                     {"channels", c.channels},
                     {"frames", c.frames(fps)}});
  j["clips"] = clips;
  j["fps"] = fps;
  bool texture = false;
  for (const auto& m : a.mesh.materials) texture = texture || m.has_texture();
  j["mesh"] = {{"vertices", a.mesh.num_vertices()},
               {"faces", a.mesh.faces.size()},
               {"max_influences", a.mesh.max_influences()},
               {"materials", a.mesh.materials.size() - 1},
               {"texture", texture},
               {"uvs", !a.mesh.uvs.empty()},
               {"vertex_colors", !a.mesh.colors.empty()}};
  j["normalization"] = normalization_json(a.normalization);
  return j;
}

void print_text(const nlohmann::json& j) {
  std::cout << j["file"].get<std::string>() << "\n";
  const auto& joints = j["joints"];
  std::cout << "joints: " << joints["count"] << " (tree depth " << joints["depth"] << ")\n";
  const auto names = joints["names"].get<std::vector<std::string>>();
  const auto parents = joints["parents"].get<std::vector<int>>();
  for (size_t k = 0; k < names.size(); ++k)
    std::cout << "  " << k << " " << names[k] << " (parent "
              << (parents[k] < 0 ? std::string("-") : names[parents[k]]) << ")\n";
  std::cout << "clips: " << j["clips"].size() << "\n";
  for (const auto& c : j["clips"])
    std::cout << "  " << c["index"] << " '" << c["name"].get<std::string>()
              << "': " << c["duration"].get<float>() << " s, " << c["keyframes"] << " keys, "
              << c["frames"] << " frames at " << j["fps"].get<float>() << " fps\n";
  const auto& m = j["mesh"];
  std::cout << "mesh: " << m["vertices"] << " vertices, " << m["faces"] << " faces, up to "
            << m["max_influences"] << " influences per vertex, " << m["materials"]
            << " materials, texture " << (m["texture"].get<bool>() ? "yes" : "no") << "\n";
  const auto& n = j["normalization"];
  if (j.contains("anim"))
    std::cout << "clip " << j["anim"]["index"] << ": " << j["anim"]["frames"]
              << " frames; joint rotations + root translation reproduce the file's joint "
                 "positions to "
              << j["anim"]["motion_fk_max_error"].get<float>() << " (normalized units)\n";
  const auto t = n["translation"].get<std::vector<float>>();
  std::cout << "normalization: scale " << n["scale"].get<float>() << ", translation ("
            << t[0] + 0.0f << ", " << t[1] + 0.0f << ", " << t[2] + 0.0f << ") ("
            << n["maps"].get<std::string>() << ")\n";
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto* command = app.add_subcommand(
      "info",
      "show a rigged asset's joints, clips, mesh and normalization; export joint positions");
  auto args = std::make_shared<InfoArgs>();
  args->config.add_to(command);
  command->add_option("asset", args->asset,
                      "rigged asset (.glb, .gltf, or what Assimp reads: .fbx, .dae, ...)");
  command->add_flag("--model", args->model,
                    "instead of an asset: the configured model's parameters and FLOPs per forward");
  command->add_flag("--json", args->json, "print JSON instead of text");
  command->add_option("--anim", args->anim, "clip name or index for --joints-out");
  command->add_option("--fps", args->fps, "resampling rate (default: data.fps)")
      ->check(finite_range(0.0, 1e6));
  command
      ->add_option("--joints-out", args->joints_out,
                   "write the clip's global joint positions (normalized space) as JSON")
      ->type_name("FILE.json");
  command
      ->add_option("--glb-out", args->glb_out,
                   "write the clip, resampled into SkelMo's motion, as an animated GLB")
      ->type_name("FILE.glb");
  command->add_option("--bvh-out", args->bvh_out, "write the resampled clip as BVH")
      ->type_name("FILE.bvh");
  command
      ->add_option("--yaw", args->yaw,
                   "degrees about +Y applied before normalization (asset front not +Z)")
      ->check(angle_degrees());
  command->callback([args] {
    const Config config = args->config.resolve().config;
    start_program(config);
    if (args->model) {
      print_model(config, args->json);
      return;
    }
    if (args->asset.empty()) throw InputError("info: give an ASSET, or --model");
    ImportOptions options = import_options(config.data);
    options.yaw_degrees = args->yaw;
    if (args->fps < 0) throw InputError("--fps must be positive");
    if (args->fps > 0) options.fps = args->fps;
    if ((!args->joints_out.empty() || !args->glb_out.empty() || !args->bvh_out.empty()) &&
        args->anim.empty())
      throw InputError("--joints-out, --glb-out and --bvh-out need --anim NAME_OR_INDEX");
    const Asset asset = import_asset(args->asset, options);
    auto j = describe(asset, options.fps);
    if (!args->anim.empty()) {
      const int clip = find_clip(asset, args->anim);
      JointPositions positions;
      const Motion motion = sample_clip(asset, clip, options.fps, &positions);
      // A Motion carries root translation and joint rotations only: report what it loses.
      const JointPositions fk = joint_positions(asset.skeleton, motion);
      float error = 0;
      for (size_t i = 0; i < fk.xyz.size(); ++i)
        error = std::max(error, std::fabs(fk.xyz[i] - positions.xyz[i]));
      j["anim"] = {{"index", clip}, {"frames", motion.frames}, {"motion_fk_max_error", error}};
      if (!args->joints_out.empty())
        write_joints_json(args->joints_out, asset.skeleton, positions, options.fps,
                          asset.normalization);
      if (!args->glb_out.empty()) export_glb(asset, motion, args->glb_out);
      if (!args->bvh_out.empty()) write_bvh(args->bvh_out, asset.skeleton, motion);
    }
    if (args->json)
      std::cout << j.dump(2) << "\n";
    else
      print_text(j);
  });
}

}  // namespace skelmo::cli
