#pragma once
// The skeleton XMLs (art/skeletons/*.xml): each `standard_skeleton` lists its bones as nested
// <bone name> elements. A PMD or PSA bone's index is its place in that depth-first order (the
// game's COLLADA converter numbers them so); the mapped <skeleton> elements only rename
// DCC-tool bones onto a standard one and add nothing the cached PMD/PSA files need.
#include <string>
#include <vector>

namespace skelmo::zeroad {

struct StandardSkeleton {
  std::string id, file;            // the XML's id attribute and the entry it came from
  std::vector<std::string> names;  // [B] depth-first
  std::vector<int> parents;        // [B] parents[b] < b; -1 for a top-level bone
  int num_bones() const { return int(names.size()); }
};

// Every standard skeleton of one XML file; InputError naming `where` when it does not parse or a
// bone has no name.
std::vector<StandardSkeleton> read_skeletons(const std::string& xml, const std::string& where);

}  // namespace skelmo::zeroad
