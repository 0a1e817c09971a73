#pragma once
// What the family generators build characters with: joints placed at rest-pose world positions
// (rest rotations stay the identity), limbs, and mesh pieces (tubes, ellipsoids) recorded per
// part; finish() builds the mesh, maps each piece's UVs onto its part's band of the texture
// atlas and normalizes the character (paper Sec. 3: bbox centred, largest side 1).
#include <string>
#include <vector>

#include "skelmo/zoo/character.h"
#include "skelmo/zoo/random.h"
#include "skelmo/zoo/tube.h"

namespace skelmo::zoo {

class Builder {
 public:
  Builder(Family family, uint64_t seed);
  Rng rng;

  // Adds a joint; throws Error for a repeated name or a parent not yet added.
  int joint(const std::string& name, int parent, const Eigen::Vector3f& position, Part part);
  // Joints through `points`, each the child of the one before (the first of `parent`), named
  // names[k]. Returns their indices.
  std::vector<int> chain(const std::vector<std::string>& names, int parent,
                         const std::vector<Eigen::Vector3f>& points, Part part);
  void limb(Part part, int side, int index, const std::vector<int>& joints, int contact = -1);
  void tube(const std::vector<int>& chain, const TubeOptions& options, Part part);
  void ellipsoid(const EllipsoidOptions& options, Part part);
  const Eigen::Vector3f& position(int joint) const { return positions_[joint]; }
  int num_joints() const { return int(positions_.size()); }

  Character finish(const std::string& name);

 private:
  struct Piece {
    bool is_tube = true;
    std::vector<int> chain;
    TubeOptions tube;
    EllipsoidOptions ellipsoid;
    Part part = Part::torso;
  };
  Character c_;
  std::vector<Eigen::Vector3f> positions_;  // [J] rest world positions
  std::vector<Piece> pieces_;
};

// Names "<prefix>_1" ... "<prefix>_n".
std::vector<std::string> numbered(const std::string& prefix, int n);
// n + 1 points from a to b (both included).
std::vector<Eigen::Vector3f> line(const Eigen::Vector3f& a, const Eigen::Vector3f& b, int n);
// "left_" or "right_" for side +1 / -1.
std::string side_name(int side);

// Family generators (one per Family), in families_*.cpp.
Character make_humanoid(uint64_t seed, Family family);  // humanoid, stylized, fantastical
Character make_quadruped(uint64_t seed);
Character make_bird(uint64_t seed);
Character make_insect(uint64_t seed);
Character make_spider(uint64_t seed);
Character make_snake(uint64_t seed);
Character make_fish(uint64_t seed);
Character make_tentacled(uint64_t seed);

}  // namespace skelmo::zoo
