#include "skelmo/data/real_source.h"

#include <algorithm>
#include <filesystem>
#include <map>

#include "skelmo/asset/import.h"
#include "skelmo/core/error.h"
#include "skelmo/core/log.h"
#include "skelmo/data/dataset.h"
#include "skelmo/zeroad/library.h"
#include "skelmo/zoo/random.h"

namespace skelmo::data {
namespace {

namespace fs = std::filesystem;

// Unseen species first, then held-out characters of the other species.
void assign_split(SampleInfo& info, const DataConfig& data, const std::string& character) {
  const float u = zoo::Rng(zoo::mix_seed(zoo::name_seed(character), 91)).uniform();
  auto set = [&](Split split, const char* reason) {
    info.split = split;
    info.split_reason = reason;
  };
  if (listed(data.real_test_species, info.species))
    set(Split::test, "unseen_species");
  else if (listed(data.real_val_species, info.species))
    set(Split::val, "unseen_species");
  else if (u < data.real_test_fraction)
    set(Split::test, "held_out_character");
  else if (u < data.real_test_fraction + data.val_fraction)
    set(Split::val, "held_out_character");
  else
    set(Split::train, "seen");
}

struct Character {
  std::string name, species, family, file;
  std::vector<std::string> states;  // [clips] the actor's animation name, lower case
  int asset = -1;
  std::vector<int> usable;  // clips of 2 frames or more at data.fps
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::vector<Character> read_index(const std::string& root) {
  const std::string path = (fs::path(root) / "index.json").string();
  if (!fs::exists(path))
    throw InputError(root + ": no index.json (run `skelmo import 0ad --out " + root + "`)");
  const nlohmann::json index = read_json_file(path);
  std::vector<Character> out;
  try {
    for (const auto& c : index.at("characters")) {
      Character character;
      character.name = c.at("name").get<std::string>();
      character.species = c.at("species").get<std::string>();
      character.family = c.at("family").get<std::string>();
      character.file = (fs::path(root) / c.at("file").get<std::string>()).string();
      for (const auto& clip : c.at("clips")) character.states.push_back(lower(clip.at("state")));
      out.push_back(std::move(character));
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": " + e.what());
  }
  return out;
}

PlanItem make_window(const Config& config, const Character& c, const ClipInfo& clip, int start,
                     int clip_frames, const std::string& id) {
  PlanItem w;
  SampleInfo& info = w.info;
  info.id = id;
  info.category = "0ad-" + c.family;
  info.motion = size_t(clip.index) < c.states.size() && !c.states[size_t(clip.index)].empty()
                    ? c.states[size_t(clip.index)]
                    : clip.name;
  info.source = c.file;
  info.species = c.species;
  info.seed = zoo::mix_seed(uint64_t(config.run.seed), zoo::name_seed(id));
  info.clip = clip.index;
  info.start_frame = start;
  info.frames = std::min(int(config.data.frames), clip_frames - start);
  assign_split(info, config.data, c.name);
  w.asset = c.asset;
  return w;
}

}  // namespace

RealSource plan_real(const Config& config, const std::string& root) {
  const DataConfig& data = config.data;
  RealSource source;
  if (root.empty()) return source;
  auto logger = log::get("dataset");
  const auto& reserved = zeroad::reserved_species();
  std::vector<Character> characters;
  const ImportOptions import = import_options(data);
  for (Character& c : read_index(root)) {
    if (std::find(reserved.begin(), reserved.end(), c.species) != reserved.end()) {
      logger->warn(
          "{}: {} is a reserved species (held out for an independent evaluation), "
          "not used",
          c.file, c.species);
      ++source.skipped;
      continue;
    }
    try {
      source.assets.push_back(import_asset(c.file, import));
    } catch (const InputError& e) {
      logger->warn("skipping {}", e.what());
      ++source.skipped;
      continue;
    }
    c.asset = int(source.assets.size()) - 1;
    for (const ClipInfo& clip : source.assets.back().clips)
      if (clip.frames(float(data.fps)) >= 2) c.usable.push_back(clip.index);
    if (c.usable.empty()) {
      logger->warn("skipping {}: no clip of 2 frames or more at {} fps", c.file, data.fps);
      ++source.skipped;
      continue;
    }
    characters.push_back(std::move(c));
  }
  const int L = int(data.frames);
  if (data.real_count == 0) {  // every window of every clip; a short tail adds little
    for (const Character& c : characters)
      for (int k : c.usable) {
        const ClipInfo& clip = source.assets[size_t(c.asset)].clips[size_t(k)];
        const int frames = clip.frames(float(data.fps));
        for (int start = 0; start < frames && (start == 0 || frames - start >= L / 2); start += L)
          source.windows.push_back(
              make_window(config, c, clip, start, frames,
                          "0ad-" + c.name + "-" + std::to_string(k) + "-" + std::to_string(start)));
      }
    return source;
  }
  std::map<std::string, std::vector<const Character*>> by_species;
  for (const Character& c : characters) by_species[c.species].push_back(&c);
  std::vector<const std::vector<const Character*>*> species;
  for (const auto& [name, list] : by_species) species.push_back(&list);
  if (species.empty()) return source;
  char prefix[32];
  for (int64_t i = 0; i < data.real_count; ++i) {
    zoo::Rng rng(zoo::mix_seed(zoo::mix_seed(uint64_t(config.run.seed), 0x7ea1), uint64_t(i)));
    const Character& c = *rng.pick(*rng.pick(species));
    const int k = rng.pick(c.usable);
    const ClipInfo& clip = source.assets[size_t(c.asset)].clips[size_t(k)];
    const int frames = clip.frames(float(data.fps));
    const int start = rng.integer(0, std::max(0, frames - L));
    std::snprintf(prefix, sizeof prefix, "0ad-%06lld-", static_cast<long long>(i));
    source.windows.push_back(
        make_window(config, c, clip, start, frames,
                    prefix + c.name + "-" + std::to_string(k) + "-" + std::to_string(start)));
  }
  return source;
}

}  // namespace skelmo::data
