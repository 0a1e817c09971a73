#include "skelmo/zeroad/skeletons.h"

#include <pugixml.hpp>

#include "skelmo/core/error.h"

namespace skelmo::zeroad {
namespace {

constexpr int kMaxDepth = 256;  // deeper nesting is refused before it can exhaust the stack

void add_bones(const pugi::xml_node& node, int parent, int depth, StandardSkeleton& skeleton,
               const std::string& where) {
  if (depth > kMaxDepth)
    throw InputError(where + ": skeleton '" + skeleton.id + "' nests bones deeper than " +
                     std::to_string(kMaxDepth));
  for (const auto& bone : node.children("bone")) {
    const std::string name = bone.attribute("name").value();
    if (name.empty())
      throw InputError(where + ": skeleton '" + skeleton.id + "' has a bone without a name");
    skeleton.names.push_back(name);
    skeleton.parents.push_back(parent);
    add_bones(bone, skeleton.num_bones() - 1, depth + 1, skeleton, where);
  }
}

}  // namespace

std::vector<StandardSkeleton> read_skeletons(const std::string& xml, const std::string& where) {
  pugi::xml_document doc;
  const auto parsed = doc.load_buffer(xml.data(), xml.size());
  if (!parsed)
    throw InputError(where + ": XML at byte " + std::to_string(parsed.offset) + ": " +
                     parsed.description());
  std::vector<StandardSkeleton> out;
  for (const auto& node : doc.child("skeletons").children("standard_skeleton")) {
    StandardSkeleton skeleton;
    skeleton.id = node.attribute("id").value();
    skeleton.file = where;
    if (skeleton.id.empty()) throw InputError(where + ": a standard_skeleton without an id");
    add_bones(node, -1, 0, skeleton, where);
    if (skeleton.names.empty())
      throw InputError(where + ": standard_skeleton '" + skeleton.id + "' has no bones");
    out.push_back(std::move(skeleton));
  }
  return out;
}

}  // namespace skelmo::zeroad
