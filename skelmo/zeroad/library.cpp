#include "skelmo/zeroad/library.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "skelmo/asset/gltf_build.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/log.h"
#include "skelmo/zeroad/archive.h"
#include "skelmo/zeroad/dds.h"
#include "skelmo/zeroad/rig.h"

namespace skelmo::zeroad {

// Rigged UI art (target and rally-point markers): animated, but nothing a video shows moving.
constexpr const char* kNotACharacter = "not_a_character";

const std::vector<SpeciesRule>& species_rules() {
  static const std::vector<SpeciesRule> rules = {
      {"skeletal/new/", "human", "biped"},  // the citizen and soldier bodies, one biped skeleton
      {"wolfhound", "dog", "quadruped"},
      {"mastiff", "dog", "quadruped"},
      {"horse", "horse", "quadruped"},
      {"pony", "horse", "quadruped"},
      {"donkey", "donkey", "quadruped"},
      {"zebra", "zebra", "quadruped"},
      {"elephant", "elephant", "quadruped"},
      {"giraffe", "giraffe", "quadruped"},
      {"croc", "crocodile", "reptile"},
      {"cattle", "cattle", "quadruped"},
      {"bull", "cattle", "quadruped"},
      {"auroch", "cattle", "quadruped"},
      {"zebu", "cattle", "quadruped"},
      {"wildebeest", "wildebeest", "quadruped"},
      {"muskox", "muskox", "quadruped"},
      {"boar", "boar", "quadruped"},
      {"pig", "pig", "quadruped"},
      {"bear", "bear", "quadruped"},
      {"lion", "lion", "quadruped"},
      {"tiger", "tiger", "quadruped"},
      {"wolf", "wolf", "quadruped"},
      {"fox", "fox", "quadruped"},
      {"goat", "goat", "quadruped"},
      {"sheep", "sheep", "quadruped"},
      {"rabbit", "rabbit", "quadruped"},
      {"rhino", "rhino", "quadruped"},
      {"hippo", "hippopotamus", "quadruped"},
      {"camel", "camel", "quadruped"},
      {"deer", "deer", "quadruped"},
      {"walrus", "walrus", "pinniped"},
      {"chicken", "chicken", "bird"},
      {"crow", "crow", "bird"},
      {"bird_circle", "crow", "bird"},
      {"hawk", "hawk", "bird"},
      {"seagull", "seagull", "bird"},
      {"peacock", "peacock", "bird"},
      {"shark", "shark", "fish"},
      {"whale", "whale", "fish"},
      {"tuna", "tuna", "fish"},
      {"fish_shoal", "tuna", "fish"},
      {"fish", "fish", "fish"},
      {"trader", "cart", "machine"},
      {"cart", "cart", "machine"},
      {"marker", "marker", kNotACharacter},
  };
  return rules;
}

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// Reserved species are matched on any path (mesh, actor, clip) that names them, so that nothing
// of theirs is read by accident: "croc" for Croc.dae, "elephant" for every elephant kind.
const std::vector<std::pair<std::string, std::string>>& reserved_patterns() {
  static const std::vector<std::pair<std::string, std::string>> patterns = {
      {"giraffe", "giraffe"},   {"croc", "crocodile"}, {"peacock", "peacock"},
      {"elephant", "elephant"}, {"shark", "shark"},    {"walrus", "walrus"}};
  return patterns;
}

// The reserved species a path names, or "".
std::string reserved_in(const std::string& path) {
  const std::string p = lower(path);
  for (const auto& [pattern, species] : reserved_patterns())
    if (p.find(pattern) != std::string::npos) return species;
  return "";
}

bool has(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

struct Character {
  std::string name, mesh, texture;
  Species species;
  std::vector<std::string> actors;
  std::vector<ActorClip> clips;  // each file once
};

nlohmann::json skipped(const std::string& what, const std::string& reason) {
  return {{"what", what}, {"reason", reason}};
}

// Groups the actors with skinned meshes by mesh: one character per mesh, its texture from the
// first actor (in entry order) that names one, its clips from all.
std::vector<Character> gather(const Archive& archive, const ImportRequest& request,
                              nlohmann::json& skips, ImportReport& report) {
  std::map<std::string, Character> by_mesh;
  std::set<std::string> reserved_seen, markers;
  for (const auto& entry : archive.list("art/actors/", ".xml")) {
    Actor actor;
    try {
      actor = read_actor(archive, entry);
    } catch (const InputError& e) {
      skips.push_back(skipped(entry, e.what()));
      continue;
    }
    if (actor.mesh.rfind("art/meshes/skeletal/", 0) != 0 || actor.clips.empty()) continue;
    const Species species = species_of(actor.mesh);
    if (species.family == kNotACharacter) {
      if (markers.insert(actor.mesh).second)
        skips.push_back(
            skipped(actor.mesh, "a game marker (" + species.species + "), not a character"));
      continue;
    }
    const std::string reserved = reserved_in(actor.mesh + " " + actor.entry);
    const bool asked = !reserved.empty() && has(request.reserved, reserved);
    if (!reserved.empty() && !asked) {
      reserved_seen.insert(actor.mesh);
      continue;
    }
    if (!request.species.empty() && !has(request.species, species.species) && !asked) continue;
    Character& c = by_mesh[actor.mesh];
    if (c.mesh.empty()) {
      c.mesh = actor.mesh;
      c.species = species;
    }
    if (c.texture.empty()) c.texture = actor.texture;
    c.actors.push_back(entry);
    for (const auto& clip : actor.clips)
      if (std::none_of(c.clips.begin(), c.clips.end(),
                       [&](const ActorClip& x) { return x.file == clip.file; }))
        c.clips.push_back(clip);
  }
  report.reserved_characters = int(reserved_seen.size());
  std::vector<Character> out;
  std::set<std::string> names;
  for (auto& [mesh, c] : by_mesh) {
    c.name = entry_stem(mesh);
    for (int k = 2; names.count(c.name); ++k) c.name = entry_stem(mesh) + "_" + std::to_string(k);
    names.insert(c.name);
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<StandardSkeleton> all_skeletons(const Archive& archive, nlohmann::json& skips) {
  std::vector<StandardSkeleton> out;
  for (const auto& entry : archive.list("art/skeletons/", ".xml")) try {
      for (auto& s : read_skeletons(archive.read(entry, 4u << 20), archive.path() + ": " + entry))
        out.push_back(std::move(s));
    } catch (const InputError& e) {
      skips.push_back(skipped(entry, e.what()));
    }
  return out;
}

// Converts one character and writes its GLB; returns its index entry. Throws InputError with
// the reason when it cannot be converted.
nlohmann::json convert(const Archive& archive, const Character& c,
                       const std::vector<StandardSkeleton>& skeletons, const std::string& out,
                       nlohmann::json& skips) {
  const std::string where = archive.path() + ": " + c.mesh;
  const Pmd pmd = read_pmd(archive.read(c.mesh), where);
  cv::Mat texture;
  if (c.texture.empty())
    skips.push_back(skipped(c.name, "no base texture in its actors: untextured"));
  else if (!archive.contains(c.texture))
    skips.push_back(skipped(c.name, c.texture + ": texture not in the archive: untextured"));
  else
    texture = read_dds(archive.read(c.texture), archive.path() + ": " + c.texture);
  std::vector<ClipSource> clips;
  std::vector<std::string> clip_skips;
  for (const auto& clip : c.clips) {
    if (const std::string r = reserved_in(clip.file); !r.empty()) {
      clip_skips.push_back(clip.file + ": a clip of a reserved species (" + r + ")");
      continue;
    }
    try {
      clips.push_back({clip, read_psa(archive.read(clip.file), archive.path() + ": " + clip.file)});
    } catch (const InputError& e) {
      clip_skips.push_back(clip.file + ": " + e.what());
    }
  }
  Rig rig = build_rig(where, pmd, texture, skeletons, clips);
  clip_skips.insert(clip_skips.end(), rig.skipped_clips.begin(), rig.skipped_clips.end());
  const auto glb = build_glb(c.name, rig.skeleton, rig.mesh, rig.clips);
  write_file_atomic(out + "/" + c.name + ".glb", std::string(glb.begin(), glb.end()));

  nlohmann::json clip_list = nlohmann::json::array();
  for (size_t k = 0; k < rig.clips.size(); ++k) {
    const Motion& m = rig.clips[k].motion;
    clip_list.push_back({{"name", rig.clips[k].name},
                         {"state", rig.clip_sources[k].state},
                         {"file", rig.clip_sources[k].file},
                         {"frames", m.frames},
                         {"fps", m.fps},
                         {"max_drift", rig.clip_drift[k]},
                         {"actor_speed", rig.clip_sources[k].speed}});
  }
  return {{"name", c.name},
          {"file", c.name + ".glb"},
          {"species", c.species.species},
          {"family", c.species.family},
          {"joints", rig.skeleton.num_joints()},
          {"vertices", rig.mesh.num_vertices()},
          {"skeleton", {{"id", rig.skeleton_id}, {"file", rig.skeleton_file}}},
          {"dropped_bones", rig.dropped_bones},
          {"sources", {{"mesh", c.mesh}, {"texture", c.texture}, {"actors", c.actors}}},
          {"clips", clip_list},
          {"skipped_clips", clip_skips}};
}

}  // namespace

Species species_of(const std::string& mesh_entry) {
  const std::string p = lower(mesh_entry);
  for (const auto& r : species_rules())
    if (p.find(r.pattern) != std::string::npos) return {r.species, r.family};
  return {lower(entry_stem(mesh_entry)), "other"};
}

const std::vector<std::string>& reserved_species() {
  static const std::vector<std::string> species = [] {
    std::vector<std::string> s;
    for (const auto& [pattern, name] : reserved_patterns()) s.push_back(name);
    return s;
  }();
  return species;
}

std::string default_archive(const std::string& root) {
  std::string base = root;
  if (base.empty()) {
    const char* env = std::getenv("SKELMO_0AD_ROOT");
    base = env && *env ? env : "/usr/share/games/0ad";
  }
  if (std::filesystem::is_regular_file(base)) return base;
  return base + "/mods/public/public.zip";
}

ImportReport import_library(const ImportRequest& request) {
  for (const auto& r : request.reserved)
    if (!has(reserved_species(), r))
      throw InputError("--reserved " + r +
                       ": not a reserved species (reserved: giraffe, "
                       "crocodile, peacock, elephant, shark, walrus)");
  if (!std::filesystem::exists(request.archive))
    throw InputError(request.archive +
                     ": no such file (install 0ad-data: scripts/setup.sh --real-data)");
  const Archive archive(request.archive);
  if (archive.list("art/actors/", ".xml").empty())  // checked before the folder is made
    throw InputError(request.archive + ": no actors (art/actors/*.xml): not the game's public.zip");
  create_directories_or_throw(request.out, "the import folder");
  ImportReport report;
  nlohmann::json skips = nlohmann::json::array(), characters = nlohmann::json::array();
  const auto skeletons = all_skeletons(archive, skips);
  const auto gathered = gather(archive, request, skips, report);
  for (const auto& c : gathered) {
    try {
      characters.push_back(convert(archive, c, skeletons, request.out, skips));
      report.characters += 1;
      report.clips += int(characters.back()["clips"].size());
      report.skipped_clips += int(characters.back()["skipped_clips"].size());
      log::get("import")->info("{} ({}, {} joints, {} clips)", c.name, c.species.species,
                               characters.back()["joints"].get<int>(),
                               characters.back()["clips"].size());
    } catch (const InputError& e) {
      skips.push_back(skipped(c.name, e.what()));
      report.skipped_characters += 1;
      log::get("import")->warn("{} skipped: {}", c.name, e.what());
    }
  }
  const nlohmann::json index = {
      {"format", "skelmo-0ad-import/1"},
      {"archive", request.archive},
      {"license",
       "0 A.D. art (c) Wildfire Games, CC-BY-SA 3.0 (https://play0ad.com); converted by SkelMo"},
      {"reserved_not_imported", report.reserved_characters},
      {"characters", characters},
      {"skipped", skips}};
  report.index = request.out + "/index.json";
  write_file_atomic(report.index, index.dump(1) + "\n");
  return report;
}

}  // namespace skelmo::zeroad
