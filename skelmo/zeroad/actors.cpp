#include "skelmo/zeroad/actors.h"

#include <pugixml.hpp>

#include <algorithm>

#include "skelmo/core/error.h"
#include "skelmo/zeroad/archive.h"

namespace skelmo::zeroad {
namespace {

constexpr int kMaxVariantDepth = 8;

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The archive holds converted files: art/meshes/x.dae -> x.dae.cached.pmd, x.png (or x.dds) ->
// x.png.cached.dds, animations x.dae -> x.dae.cached.psa.
std::string cached(const std::string& folder, const std::string& path, const std::string& ext) {
  return folder + path + ".cached" + ext;
}

// The cached texture, else the file itself when the archive holds it unconverted.
std::string find_texture(const Archive& archive, const std::string& path) {
  const std::string entry = texture_entry(path), raw = "art/textures/skins/" + path;
  return !archive.contains(entry) && ends_with(path, ".dds") && archive.contains(raw) ? raw : entry;
}

pugi::xml_document parse(const Archive& archive, const std::string& entry) {
  const std::string xml = archive.read(entry, 4u << 20);
  pugi::xml_document doc;
  const auto parsed = doc.load_buffer(xml.data(), xml.size());
  if (!parsed)
    throw InputError(archive.path() + ": " + entry + ": XML at byte " +
                     std::to_string(parsed.offset) + ": " + parsed.description());
  return doc;
}

void read_variant(const Archive& archive, const pugi::xml_node& variant, int depth, Actor& actor) {
  if (depth > kMaxVariantDepth)
    throw InputError(archive.path() + ": " + actor.entry + ": variant files nest deeper than " +
                     std::to_string(kMaxVariantDepth) + " (a cycle?)");
  if (const auto mesh = variant.child("mesh"); mesh && actor.mesh.empty())
    actor.mesh = mesh_entry(mesh.text().get());
  for (const auto& texture : variant.child("textures").children("texture"))
    if (std::string(texture.attribute("name").value()) == "baseTex" && actor.texture.empty())
      actor.texture = find_texture(archive, texture.attribute("file").value());
  for (const auto& animation : variant.child("animations").children("animation")) {
    ActorClip clip;
    clip.state = animation.attribute("name").value();
    clip.file = animation_entry(animation.attribute("file").value());
    const int percent = animation.attribute("speed").as_int(100);
    clip.speed = percent > 0 ? percent / 100.0f : 1.0f;
    const bool seen = std::any_of(actor.clips.begin(), actor.clips.end(),
                                  [&](const ActorClip& c) { return c.file == clip.file; });
    if (!seen && !clip.file.empty()) actor.clips.push_back(clip);
  }
  // A variant file's own content comes after the variant's (the game reads it first, but only
  // the first mesh and texture count here and files rarely set both).
  if (const std::string file = variant.attribute("file").value(); !file.empty()) {
    const std::string entry = "art/variants/" + file;
    if (!archive.contains(entry))
      throw InputError(archive.path() + ": " + actor.entry + ": variant file '" + file +
                       "' is not in the archive");
    const auto doc = parse(archive, entry);
    read_variant(archive, doc.child("variant"), depth + 1, actor);
  }
}

}  // namespace

std::string mesh_entry(const std::string& path) {
  return cached("art/meshes/", path, ".pmd");
}
std::string texture_entry(const std::string& path) {
  return cached("art/textures/skins/", path, ".dds");
}
std::string animation_entry(const std::string& path) {
  return path.empty() ? "" : cached("art/animation/", path, ".psa");
}

std::string entry_stem(const std::string& entry) {
  const std::string name = entry.substr(entry.find_last_of('/') + 1);
  return name.substr(0, name.find('.'));
}

Actor read_actor(const Archive& archive, const std::string& entry) {
  const auto doc = parse(archive, entry);
  Actor actor;
  actor.entry = entry;
  // A quality-levelled actor holds one <actor> per level; the last is the finest.
  auto root = doc.child("actor");
  for (const auto& level : doc.child("qualitylevels").children("actor")) root = level;
  if (!root) throw InputError(archive.path() + ": " + entry + ": no <actor> root element");
  for (const auto& group : root.children("group"))
    for (const auto& variant : group.children("variant")) read_variant(archive, variant, 0, actor);
  return actor;
}

}  // namespace skelmo::zeroad
