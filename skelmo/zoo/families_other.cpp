// Families without an upright stance: hexapod insects and octopod spiders (legs with a coxa that
// swings about the vertical), snakes and worms, fish, tentacled creatures. Units are arbitrary
// here; Builder::finish normalizes.
#include <cmath>

#include "skelmo/zoo/builder.h"

namespace skelmo::zoo {
namespace {

using V3 = Eigen::Vector3f;

// An arthropod's proportions, drawn once; spiders have longer legs and a bigger abdomen.
struct ArthropodShape {
  bool spider = false;
  int pairs = 3;  // leg pairs
  float height, thorax, body_r, leg_r, femur, tibia, coxa;
  float lift;  // femur elevation, radians
  int abdomen_n;
  float abdomen_r;
};

ArthropodShape draw_arthropod_shape(Rng& r, bool spider) {
  ArthropodShape s;
  s.spider = spider;
  s.pairs = spider ? 4 : 3;
  s.height = r.range(0.1f, 0.18f);
  s.thorax = r.range(0.12f, 0.2f);
  s.body_r = r.range(0.05f, 0.08f);
  s.leg_r = r.range(0.012f, 0.02f);
  s.femur = r.range(0.14f, 0.26f) * (spider ? 1.3f : 1.0f);
  s.tibia = s.femur * r.range(1.0f, 1.4f);
  s.coxa = r.range(0.02f, 0.05f);
  s.lift = r.range(0.5f, 0.9f);
  s.abdomen_n = spider ? r.integer(1, 2) : r.integer(2, 4);
  s.abdomen_r = s.body_r * (spider ? r.range(1.4f, 2.0f) : r.range(0.9f, 1.3f));
  return s;
}

// What the feelers, mouthparts and legs attach to.
struct ArthropodBody {
  int root = -1, head = -1;
  V3 head_centre;  // of the head ellipsoid
};

// The thorax (the root), the head in front and the abdomen chain behind, with their meshes.
ArthropodBody add_arthropod_body(Builder& b, const ArthropodShape& s) {
  const float height = s.height, thorax = s.thorax, body_r = s.body_r;
  const int abdomen_n = s.abdomen_n;
  const int root =
      b.joint(s.spider ? "cephalothorax" : "thorax", -1, V3(0, height, 0), Part::torso);
  const int head = b.joint("head", root, V3(0, height, 0.5f * thorax + 0.3f * body_r), Part::head);
  const int head_end =
      b.joint("head_end", head, V3(0, height, 0.5f * thorax + 1.4f * body_r), Part::head);
  std::vector<int> abdomen{root};
  const float abdomen_len = s.abdomen_r * 2.2f;
  for (int k = 1; k <= abdomen_n; ++k)
    abdomen.push_back(b.joint("abdomen_" + std::to_string(k), abdomen.back(),
                              V3(0, height + 0.2f * body_r * float(k),
                                 -0.5f * thorax - abdomen_len * float(k) / abdomen_n),
                              Part::tail));
  b.limb(Part::torso, 0, 0, {root});
  b.limb(Part::head, 0, 0, {head, head_end});
  b.limb(Part::tail, 0, 0, std::vector<int>(abdomen.begin() + 1, abdomen.end()));

  TubeOptions t;
  t.radii = {body_r, 0.8f * body_r};
  t.section = {1.0f, 0.7f};
  t.reference = V3::UnitX();
  t.cap = 0.8f;
  b.tube({root, head}, t, Part::torso);
  EllipsoidOptions he;
  he.centre = 0.5f * (b.position(head) + b.position(head_end));
  he.radii = V3(0.8f, 0.7f, 0.9f) * body_r;
  he.joint = head;
  b.ellipsoid(he, Part::head);
  TubeOptions at;
  for (int k = 0; k <= abdomen_n; ++k)
    at.radii.push_back(k == 0 ? 0.6f * body_r : s.abdomen_r * (k == abdomen_n ? 0.7f : 1.0f));
  at.section = {1.0f, 0.85f};
  at.reference = V3::UnitX();
  at.cap = 1.0f;
  at.segments = 18;
  b.tube(abdomen, at, Part::tail);
  return {root, head, he.centre};
}

// Feelers: antennae (insects) or pedipalps (spiders), two joints and a tip each side.
void add_feelers(Builder& b, const ArthropodShape& s, const ArthropodBody& body) {
  Rng& r = b.rng;
  const bool spider = s.spider;
  const float body_r = s.body_r;
  const int feeler_n = spider ? 2 : r.integer(2, 3);
  const float feeler = spider ? 0.6f * s.femur : r.range(0.15f, 0.35f);
  for (int side : {1, -1}) {
    const V3 base =
        body.head_centre + V3(float(side) * 0.4f * body_r, 0.3f * body_r, 0.4f * body_r);
    const V3 dir = spider ? V3(float(side) * 0.3f, -0.3f, 1.0f).normalized()
                          : V3(float(side) * 0.5f, 0.8f, 1.0f).normalized();
    const auto f =
        b.chain(numbered(side_name(side) + (spider ? "pedipalp" : "antenna"), feeler_n + 1),
                body.head, line(base, base + feeler * dir, feeler_n), Part::head);
    TubeOptions o;
    o.radius = spider ? s.leg_r : 0.5f * s.leg_r;
    o.end_radius = 0.4f * o.radius;
    o.segments = 8;
    o.rings_per_bone = 2;
    b.tube(f, o, Part::head);
  }
}

// Mouthparts: fangs (spiders) or mandibles (insects), a joint and a tip each side.
void add_mouthparts(Builder& b, const ArthropodShape& s, const ArthropodBody& body) {
  const float body_r = s.body_r;
  for (int side : {1, -1}) {
    const V3 base =
        body.head_centre + V3(float(side) * 0.3f * body_r, -0.3f * body_r, 0.6f * body_r);
    const V3 dir = V3(-float(side) * 0.3f, -0.6f, 1.0f).normalized();
    const std::string n = side_name(side) + (s.spider ? "fang" : "mandible");
    const auto m =
        b.chain({n + "_1", n + "_2"}, body.head, {base, base + 0.7f * body_r * dir}, Part::head);
    TubeOptions o;
    o.radii = {0.25f * body_r, 0.06f * body_r};
    o.segments = 8;
    o.rings_per_bone = 2;
    o.cap = 0.5f;
    b.tube(m, o, Part::head);
  }
}

// Legs: a coxa out of the thorax's side, the femur rising, the tibia down to the ground.
void add_arthropod_legs(Builder& b, const ArthropodShape& s, int root) {
  const int pairs = s.pairs;
  const float leg_r = s.leg_r, tibia = s.tibia;
  for (int i = 0; i < pairs; ++i) {
    const float along = pairs == 1 ? 0 : 0.5f - float(i) / float(pairs - 1);  // front +0.5
    const float sweep = along * (s.spider ? 1.8f : 1.4f);
    for (int side : {1, -1}) {
      const V3 out(float(side) * std::cos(sweep), 0, std::sin(sweep));
      const V3 c0(float(side) * 0.8f * s.body_r, s.height - 0.2f * s.body_r, along * s.thorax);
      const V3 c1 = c0 + s.coxa * out;
      const V3 c2 = c1 + s.femur * (std::cos(s.lift) * out + V3(0, std::sin(s.lift), 0));
      const float drop = c2.y() - 0.6f * leg_r;
      const float reach = std::sqrt(std::max(1e-4f, tibia * tibia - drop * drop));
      const V3 c3(c2.x() + reach * out.x(), 0.6f * leg_r, c2.z() + reach * out.z());
      const std::string p = side_name(side) + "leg_" + std::to_string(i + 1) + "_";
      const auto j = b.chain({p + "coxa", p + "femur", p + "tibia", p + "tarsus"}, root,
                             {c0, c1, c2, c3}, Part::leg);
      TubeOptions o;
      o.radii = {1.3f * leg_r, 1.2f * leg_r, leg_r, 0.6f * leg_r};
      o.segments = 10;
      o.rings_per_bone = 3;
      o.cap = 0.5f;
      b.tube(j, o, Part::leg);
      b.limb(Part::leg, side, i, j, 3);
    }
  }
}

// Insects (3 leg pairs) and spiders (4): a thorax (the root) with legs, a head in front and an
// abdomen chain behind.
Character make_arthropod(uint64_t seed, Family family) {
  Builder b(family, seed);
  Rng& r = b.rng;
  const bool spider = family == Family::spider;
  const ArthropodShape s = draw_arthropod_shape(r, spider);
  const ArthropodBody body = add_arthropod_body(b, s);
  add_feelers(b, s, body);
  if (spider || r.chance(0.5f)) add_mouthparts(b, s, body);  // spiders always have fangs
  add_arthropod_legs(b, s, body.root);
  return b.finish(to_string(family));
}

}  // namespace

Character make_insect(uint64_t seed) {
  return make_arthropod(seed, Family::insect);
}
Character make_spider(uint64_t seed) {
  return make_arthropod(seed, Family::spider);
}

Character make_snake(uint64_t seed) {
  Builder b(Family::snake, seed);
  Rng& r = b.rng;
  const bool worm = r.chance(0.3f);
  const float length = r.range(0.8f, 1.2f),
              radius = length * (worm ? r.range(0.04f, 0.07f) : r.range(0.02f, 0.035f));
  const int front_n = r.integer(4, 12), tail_n = r.integer(4, 16);
  const float wiggle = r.range(0.08f, 0.2f) * length, wavelength = r.range(0.5f, 0.9f) * length;
  const float phase = r.range(0.0f, 6.28f), raise = worm ? 0.0f : r.range(0.0f, 0.15f) * length;
  // Centre line along z (head at +z), an S-curve sideways, the front raised for snakes.
  const float front_len = 0.45f * length, tail_len = 0.55f * length;
  auto point = [&](float z) {
    const float up = z > 0.3f * front_len
                         ? raise * std::pow((z - 0.3f * front_len) / (0.7f * front_len), 2.0f)
                         : 0.0f;
    return V3(wiggle * std::sin(6.2832f * z / wavelength + phase), radius + up, z);
  };
  const int root = b.joint("body", -1, point(0), Part::torso);
  std::vector<int> front{root}, tail{root};
  for (int k = 1; k <= front_n; ++k)
    front.push_back(b.joint(k == front_n ? "neck" : "spine_" + std::to_string(k), front.back(),
                            point(front_len * float(k) / float(front_n)),
                            k == front_n ? Part::neck : Part::torso));
  const V3 dir = (b.position(front.back()) - b.position(front[front.size() - 2])).normalized();
  const float head_len = worm ? 2.0f * radius : r.range(3.0f, 5.0f) * radius;
  const int head =
      b.joint("head", front.back(), b.position(front.back()) + 0.5f * head_len * dir, Part::head);
  const int jaw = b.joint("head_end", head, b.position(head) + head_len * dir, Part::head);
  for (int k = 1; k <= tail_n; ++k)
    tail.push_back(b.joint("tail_" + std::to_string(k), tail.back(),
                           point(-tail_len * float(k) / float(tail_n)), Part::tail));
  b.limb(Part::torso, 0, 0, front);
  b.limb(Part::head, 0, 0, {head, jaw});
  b.limb(Part::tail, 0, 0, tail);

  TubeOptions o;
  o.radius = radius;
  o.section = {1.0f, worm ? 1.0f : 0.8f};
  o.reference = V3::UnitX();
  o.rings_per_bone = 2;
  o.segments = 14;
  std::vector<int> body = front;
  body.push_back(head);
  b.tube(body, o, Part::torso);
  o.radius = radius;
  o.end_radius = worm ? 0.8f * radius : 0.15f * radius;
  o.cap = 0.8f;
  b.tube(tail, o, Part::tail);
  TubeOptions h;
  h.radii = {1.1f * radius, worm ? 0.8f * radius : 0.5f * radius};
  h.section = {1.3f, 0.8f};
  h.reference = V3::UnitX();
  h.cap = 0.8f;
  h.segments = 14;
  b.tube({head, jaw}, h, Part::head);
  return b.finish(worm ? "worm" : "snake");
}

Character make_fish(uint64_t seed) {
  Builder b(Family::fish, seed);
  Rng& r = b.rng;
  const float length = r.range(0.6f, 1.0f), depth = length * r.range(0.1f, 0.2f);
  const float width = r.range(0.35f, 0.6f);  // body width over depth
  const int spine_n = r.integer(4, 8), fin_n = r.integer(2, 3);
  const float tail_fin = r.range(0.12f, 0.25f) * length, fin = r.range(0.06f, 0.14f) * length;
  const int root = b.joint("body", -1, V3(0, 0, 0.1f * length), Part::torso);
  const int head = b.joint("head", root, V3(0, 0, 0.3f * length), Part::head);
  const int snout = b.joint("head_end", head, V3(0, -0.02f * length, 0.45f * length), Part::head);
  std::vector<int> spine{root};
  for (int k = 1; k <= spine_n; ++k)
    spine.push_back(b.joint("spine_" + std::to_string(k), spine.back(),
                            V3(0, 0, 0.1f * length - 0.45f * length * float(k) / spine_n),
                            Part::torso));
  b.limb(Part::torso, 0, 0, spine);
  b.limb(Part::head, 0, 0, {head, snout});
  TubeOptions o;
  for (int k = 0; k <= spine_n; ++k)
    o.radii.push_back(depth * (1.0f - 0.75f * std::pow(float(k) / spine_n, 1.5f)));
  o.section = {1.0f, width};
  o.reference = V3::UnitY();
  o.segments = 18;
  o.rings_per_bone = 2;
  o.cap = 0.3f;
  b.tube(spine, o, Part::torso);
  TubeOptions h;
  h.radii = {depth, 0.75f * depth, 0.25f * depth};
  h.section = {1.0f, width};
  h.reference = V3::UnitY();
  h.segments = 18;
  h.cap = 0.6f;
  b.tube({root, head, snout}, h, Part::head);

  // Fins: flat tubes. The tail fin fans up and down behind the last spine joint.
  auto fin_chain = [&](const std::string& name, int parent, const V3& base, const V3& dir,
                       float len, const V3& flat, float chord, int side, Part part) {
    const auto j =
        b.chain(numbered(name, fin_n), parent, line(base, base + len * dir, fin_n - 1), part);
    TubeOptions f;
    f.radii.assign(fin_n, chord);
    f.radii.back() = 0.5f * chord;
    f.section = {1.0f, 0.12f};
    f.reference = flat;
    f.segments = 12;
    f.rings_per_bone = 2;
    f.cap = 0.5f;
    b.tube(j, f, Part::fin);
    b.limb(part, side, 0, j);
  };
  const V3 tail_p = b.position(spine.back());
  fin_chain("tail_fin", spine.back(), tail_p, V3(0, 0, -1), tail_fin, V3::UnitY(),
            r.range(0.5f, 1.0f) * tail_fin, 0, Part::fin);
  const int mid = spine[spine_n / 2];
  fin_chain("dorsal_fin", mid, b.position(mid) + V3(0, 0.8f * depth, 0),
            V3(0, 0.6f, -1).normalized(), r.range(0.8f, 1.5f) * fin, V3::UnitZ(), 0.6f * fin, 0,
            Part::fin);
  for (int side : {1, -1})
    fin_chain(side_name(side) + "pectoral_fin", root,
              V3(float(side) * 0.4f * width * depth, -0.4f * depth, 0.1f * length),
              V3(float(side), -0.4f, -0.6f).normalized(), fin, V3::UnitZ(), 0.4f * fin, side,
              Part::fin);
  return b.finish("fish");
}

Character make_tentacled(uint64_t seed) {
  Builder b(Family::tentacled, seed);
  Rng& r = b.rng;
  const int n = r.integer(4, 10), k = std::min(r.integer(3, 6), 60 / n);
  const float mantle = r.range(0.15f, 0.25f), height = r.range(0.15f, 0.35f);
  const float reach = r.range(0.35f, 0.6f), tr = r.range(0.25f, 0.4f) * mantle;
  const float curl = r.range(0.0f, 0.6f);
  const int root = b.joint("mantle", -1, V3(0, height + 0.4f * mantle, 0), Part::torso);
  const int top =
      b.joint("mantle_top", root, V3(0, height + 1.9f * mantle, -0.3f * mantle), Part::head);
  b.limb(Part::torso, 0, 0, {root});
  b.limb(Part::head, 0, 0, {top});
  TubeOptions body;
  body.radii = {0.9f * mantle, 0.8f * mantle};
  body.section = {1.0f, 0.9f};
  body.reference = V3::UnitX();
  body.cap = 0.9f;
  body.segments = 20;
  body.rings_per_bone = 6;
  b.tube({root, top}, body, Part::head);
  for (int e = 0; e < 2; ++e) {  // eyes, so the front reads
    EllipsoidOptions eye;
    eye.centre =
        b.position(root) + V3((e ? 1.0f : -1.0f) * 0.45f * mantle, 0.4f * mantle, 0.75f * mantle);
    eye.radii = V3(0.2f, 0.2f, 0.2f) * mantle;
    eye.joint = root;
    eye.segments = 10;
    eye.rings = 6;
    b.ellipsoid(eye, Part::head);
  }
  for (int i = 0; i < n; ++i) {
    // Evenly around, starting at the back so the front pair frames the face.
    const float a = 6.2832f * (float(i) + 0.5f) / float(n);
    const V3 out(std::sin(a), 0, std::cos(a));
    std::vector<Eigen::Vector3f> p;
    for (int s = 0; s < k; ++s) {
      const float t = float(s) / float(k - 1);
      const float rad = 0.5f * mantle + reach * t;
      const float y =
          height * (1.0f - std::sqrt(t)) + tr * (1.0f - 0.7f * t) + curl * reach * t * t * t;
      p.push_back(V3(rad * out.x(), y, rad * out.z()));
    }
    const auto j =
        b.chain(numbered("tentacle_" + std::to_string(i + 1), k), root, p, Part::tentacle);
    TubeOptions o;
    o.radius = tr;
    o.end_radius = 0.2f * tr;
    o.segments = 10;
    o.rings_per_bone = 3;
    o.cap = 0.8f;
    b.tube(j, o, Part::tentacle);
    const int side = std::abs(out.x()) < 1e-3f ? 0 : (out.x() > 0 ? 1 : -1);
    b.limb(Part::tentacle, side, i, j);
  }
  return b.finish("tentacled");
}

}  // namespace skelmo::zoo
