// Families that stand on two or four legs: humanoid, stylized humanoid (big head, short limbs),
// fantastical (more arms, wings, tail, horns), quadruped and bird. Units are arbitrary here
// (about 1 tall); Builder::finish normalizes.
#include <cmath>

#include "skelmo/zoo/builder.h"

namespace skelmo::zoo {
namespace {

using V3 = Eigen::Vector3f;
using V2f = Eigen::Vector2f;

struct LegShape {
  float length = 0.45f;  // hip to ankle
  float upper = 0.5f;    // share of the upper bone
  float radius = 0.04f;
  float foot = 0.1f;      // ankle to toe
  V3 bend = V3::UnitZ();  // where the knee points (horizontal)
};

// A leg from `hip` straight down to an ankle one foot radius above the ground (y = 0), the knee
// pushed a little along `bend` (so the rest pose says which way it bends), the toe forward.
void add_leg(Builder& b, const std::string& prefix, int parent, const V3& hip, int side, int index,
             const LegShape& s) {
  const float foot_r = 0.65f * s.radius;
  const V3 ankle(hip.x(), foot_r, hip.z());
  const V3 knee = hip + s.upper * (ankle - hip) + 0.08f * s.length * s.bend;
  const V3 toe = ankle + V3(0, 0, s.foot);
  const auto j =
      b.chain({prefix + "upper_leg", prefix + "lower_leg", prefix + "foot", prefix + "toe"}, parent,
              {hip, knee, ankle, toe}, Part::leg);
  TubeOptions o;
  o.radii = {s.radius, 0.75f * s.radius, foot_r};
  o.cap = 0.6f;
  b.tube({j[0], j[1], j[2]}, o, Part::leg);
  o.radii = {foot_r, 0.7f * foot_r};
  o.section = {1.4f, 1.0f};
  o.reference = V3::UnitX();
  o.rings_per_bone = 3;
  b.tube({j[2], j[3]}, o, Part::leg);
  b.limb(Part::leg, side, index, j, 2);
}

// An arm from `shoulder` (a clavicle joint) out to the hand tip along `dir`.
void add_arm(Builder& b, const std::string& side_prefix, const std::string& suffix, int parent,
             const V3& clavicle, const V3& shoulder, const V3& dir, float length, float radius,
             int side, int index) {
  auto n = [&](const std::string& base) { return side_prefix + base + suffix; };
  const V3 elbow = shoulder + 0.5f * length * dir, wrist = shoulder + 0.92f * length * dir;
  const V3 tip = wrist + 0.22f * length * dir;
  const auto j = b.chain({n("shoulder"), n("upper_arm"), n("lower_arm"), n("hand"), n("hand_tip")},
                         parent, {clavicle, shoulder, elbow, wrist, tip}, Part::arm);
  TubeOptions o;
  o.radii = {0.8f * radius, radius};
  o.rings_per_bone = 2;
  b.tube({j[0], j[1]}, o, Part::arm);
  o.radii = {radius, 0.8f * radius, 0.65f * radius};
  o.rings_per_bone = 4;
  o.cap = 0.5f;
  b.tube({j[1], j[2], j[3]}, o, Part::arm);
  o.radii = {0.8f * radius, 0.5f * radius};
  o.section = {1.3f, 0.6f};
  o.reference = V3::UnitZ();
  o.cap = 0.8f;
  o.rings_per_bone = 3;
  b.tube({j[3], j[4]}, o, Part::arm);
  b.limb(Part::arm, side, index, j);
}

// A wing of three bones out along +-X from `root`, flat in the horizontal plane.
void add_wing(Builder& b, int parent, const V3& root, int side, float span, float chord) {
  const std::string p = side_name(side) + "wing";
  const V3 dir = V3(float(side), 0.1f, -0.25f).normalized();
  const auto j = b.chain(numbered(p, 4), parent,
                         {root, root + 0.35f * span * dir, root + 0.7f * span * dir,
                          root + span * dir + V3(0, 0, -0.1f * span)},
                         Part::wing);
  TubeOptions o;
  o.radii = {chord, 0.9f * chord, 0.6f * chord, 0.15f * chord};
  o.section = {0.15f, 1.0f};
  o.reference = V3::UnitY();
  o.cap = 0.3f;
  b.tube(j, o, Part::wing);
  b.limb(Part::wing, side, 0, j);
}

// A tail from `root` along `dir`, tapering.
void add_tail(Builder& b, int parent, const V3& root, const V3& dir, float length, int joints,
              float radius, const V2f& section = V2f(1.0f, 1.0f)) {
  const auto j = b.chain(numbered("tail", joints), parent,
                         line(root, root + length * dir.normalized(), joints - 1), Part::tail);
  TubeOptions o;
  for (int k = 0; k < joints; ++k)
    o.radii.push_back(radius * (1.0f - 0.8f * float(k) / float(joints - 1)));
  o.rings_per_bone = 3;
  o.section = section;
  o.reference = V3::UnitX();
  o.cap = 0.6f;
  b.tube(j, o, Part::tail);
  b.limb(Part::tail, 0, 0, j);
}

// A humanoid's proportions, drawn once: stylized ones have a big head and short limbs,
// fantastical ones fewer spine joints (room for more arm pairs).
struct HumanoidShape {
  float leg, torso, head_r, neck, hip_w, shoulder_w, arm, limb_r, body_r;
  float arm_angle;  // A-pose: radians from hanging straight down
  int spine_n, neck_n;
};

HumanoidShape draw_humanoid_shape(Rng& r, bool stylized, bool fantastic) {
  HumanoidShape s;
  s.leg = stylized ? r.range(0.2f, 0.3f) : r.range(0.42f, 0.5f);
  s.torso = stylized ? r.range(0.2f, 0.28f) : r.range(0.27f, 0.33f);
  s.head_r = stylized ? r.range(0.15f, 0.22f) : r.range(0.08f, 0.1f);
  s.neck = stylized ? r.range(0.02f, 0.04f) : r.range(0.05f, 0.08f);
  s.hip_w = r.range(0.06f, 0.1f);
  s.shoulder_w = r.range(0.14f, 0.2f);
  s.arm = stylized ? r.range(0.2f, 0.3f) : r.range(0.36f, 0.44f);
  s.limb_r = stylized ? r.range(0.04f, 0.06f) : r.range(0.03f, 0.045f);
  s.body_r = (stylized ? 1.3f : 1.0f) * r.range(0.09f, 0.13f);
  s.arm_angle = r.range(0.5f, 0.9f);
  s.spine_n = stylized ? r.integer(1, 2) : r.integer(2, fantastic ? 3 : 4);
  s.neck_n = r.integer(1, 2);
  return s;
}

// What the limbs attach to: the trunk's joints and the head ellipsoid's centre.
struct HumanoidTrunk {
  int pelvis = -1, chest = -1, head = -1;
  std::vector<int> spine;  // pelvis first, chest last
  V3 chest_p, head_centre;
};

// Pelvis, spine, neck and head joints with their limbs, body, neck and head meshes (and a nose,
// so the head shows which way it faces).
HumanoidTrunk add_humanoid_trunk(Builder& b, const HumanoidShape& s, bool stylized) {
  HumanoidTrunk t;
  const float hip_y = s.leg + 0.65f * s.limb_r;
  t.pelvis = b.joint("pelvis", -1, V3(0, hip_y + 0.03f, 0), Part::torso);
  std::vector<int>& spine = t.spine;
  spine.push_back(t.pelvis);
  for (int k = 1; k <= s.spine_n; ++k)
    spine.push_back(b.joint("spine_" + std::to_string(k), spine.back(),
                            V3(0, hip_y + 0.03f + s.torso * float(k) / float(s.spine_n), 0),
                            Part::torso));
  t.chest = spine.back();
  t.chest_p = b.position(t.chest);
  const V3& chest_p = t.chest_p;
  std::vector<int> neck_chain{t.chest};
  for (int k = 1; k <= s.neck_n; ++k)
    neck_chain.push_back(b.joint("neck_" + std::to_string(k), neck_chain.back(),
                                 chest_p + V3(0, s.neck * float(k) / float(s.neck_n + 1), 0),
                                 Part::neck));
  t.head = b.joint("head", neck_chain.back(), chest_p + V3(0, s.neck, 0), Part::head);
  const int head_end =
      b.joint("head_end", t.head, chest_p + V3(0, s.neck + 1.9f * s.head_r, 0), Part::head);
  neck_chain.push_back(t.head);
  b.limb(Part::torso, 0, 0, spine);
  b.limb(Part::neck, 0, 0, std::vector<int>(neck_chain.begin() + 1, neck_chain.end()));
  b.limb(Part::head, 0, 0, {t.head, head_end});

  TubeOptions body;
  for (int k = 0; k <= s.spine_n; ++k) {
    const float x = float(k) / float(s.spine_n);
    body.radii.push_back(s.body_r * (0.95f - 0.25f * std::sin(float(M_PI) * x) + 0.1f * x));
  }
  if (s.spine_n == 1) body.radii = {s.body_r, 1.05f * s.body_r};
  body.section = {1.0f, 0.65f};
  body.reference = V3::UnitX();
  body.cap = 0.7f;
  body.segments = 20;
  b.tube(spine, body, Part::torso);
  TubeOptions nt;
  nt.radius = stylized ? 0.35f * s.limb_r + 0.2f * s.head_r : 0.45f * s.head_r;
  nt.rings_per_bone = 2;
  b.tube(neck_chain, nt, Part::neck);
  EllipsoidOptions he;
  he.centre = chest_p + V3(0, s.neck + 0.95f * s.head_r, 0.1f * s.head_r);
  he.radii = stylized ? V3(1.0f, 0.95f, 0.95f) * s.head_r : V3(0.85f, 1.0f, 0.95f) * s.head_r;
  he.joint = t.head;
  he.segments = 20;
  he.rings = 10;
  b.ellipsoid(he, Part::head);
  t.head_centre = he.centre;
  EllipsoidOptions nose;
  nose.centre = he.centre + V3(0, -0.1f * s.head_r, 0.9f * he.radii.z());
  nose.radii = V3(0.18f, 0.2f, 0.25f) * s.head_r;
  nose.joint = t.head;
  nose.segments = 10;
  nose.rings = 5;
  b.ellipsoid(nose, Part::head);
  return t;
}

// `pairs` pairs of arms: the first from the chest, lower pairs from the spine below it.
void add_humanoid_arms(Builder& b, const HumanoidShape& s, const HumanoidTrunk& t, int pairs) {
  for (int p = 0; p < pairs; ++p) {
    const int parent = p == 0 ? t.chest : t.spine[std::max(1, s.spine_n - 1)];
    const V3 at = b.position(parent) + V3(0, -0.04f - 0.08f * float(p), 0);
    for (int side : {1, -1}) {
      const float a = s.arm_angle + 0.25f * float(p);
      const V3 dir(float(side) * std::sin(a), -std::cos(a), 0.1f * float(p));
      add_arm(b, side_name(side), p == 0 ? "" : "_" + std::to_string(p + 1), parent,
              at + V3(float(side) * 0.3f * s.shoulder_w, 0, 0.3f * s.body_r * 0.65f),
              at + V3(float(side) * s.shoulder_w, 0, 0), dir.normalized(), s.arm, s.limb_r, side,
              p);
    }
  }
}

// A stylized humanoid's ears: flat, pointing up and out from the top of the head.
void add_ears(Builder& b, const HumanoidShape& s, const HumanoidTrunk& t) {
  Rng& r = b.rng;
  const float head_r = s.head_r;
  const float ear = r.range(0.3f, 0.8f) * head_r;
  for (int side : {1, -1}) {
    const V3 base = t.head_centre + V3(float(side) * 0.6f * head_r, 0.6f * head_r, 0);
    const V3 dir = V3(float(side) * 0.5f, 1.0f, -0.1f).normalized();
    const auto e = b.chain({side_name(side) + "ear_1", side_name(side) + "ear_2"}, t.head,
                           {base, base + ear * dir}, Part::head);
    TubeOptions o;
    o.radii = {0.35f * head_r, 0.1f * head_r};
    o.section = {1.0f, 0.4f};
    o.reference = V3::UnitX();
    o.cap = 0.8f;
    b.tube(e, o, Part::head);
  }
}

// What makes a being fantastical, each drawn by chance: wings, a tail, horns.
void add_fantastic_parts(Builder& b, const HumanoidShape& s, const HumanoidTrunk& t) {
  Rng& r = b.rng;
  const float head_r = s.head_r, body_r = s.body_r;
  if (r.chance(0.7f)) {
    const float span = r.range(0.4f, 0.7f), chord = r.range(0.08f, 0.14f);
    for (int side : {1, -1})
      add_wing(b, t.chest,
               t.chest_p + V3(float(side) * 0.4f * s.shoulder_w, -0.05f, -0.6f * body_r), side,
               span, chord);
  }
  if (r.chance(0.6f))
    add_tail(b, t.pelvis, b.position(t.pelvis) + V3(0, -0.02f, -0.5f * body_r),
             V3(0, -r.range(0.4f, 1.2f), -1), r.range(0.3f, 0.5f), r.integer(3, 6), 0.5f * body_r);
  if (r.chance(0.6f))
    for (int side : {1, -1}) {
      const V3 base = t.head_centre + V3(float(side) * 0.45f * head_r, 0.75f * head_r, 0);
      const V3 dir = V3(float(side) * 0.6f, 1.0f, -0.3f).normalized();
      const float len = r.range(0.5f, 1.0f) * head_r;
      const auto h = b.chain({side_name(side) + "horn_1", side_name(side) + "horn_2"}, t.head,
                             {base, base + len * dir}, Part::head);
      TubeOptions o;
      o.radii = {0.22f * head_r, 0.03f * head_r};
      o.cap = 0.3f;
      o.segments = 10;
      b.tube(h, o, Part::head);
    }
}

}  // namespace

Character make_humanoid(uint64_t seed, Family family) {
  Builder b(family, seed);
  Rng& r = b.rng;
  const bool stylized = family == Family::stylized, fantastic = family == Family::fantastical;
  const HumanoidShape s = draw_humanoid_shape(r, stylized, fantastic);
  const HumanoidTrunk t = add_humanoid_trunk(b, s, stylized);
  // Arms: one pair, or two or three for fantastical beings.
  add_humanoid_arms(b, s, t, fantastic ? r.integer(2, 3) : 1);
  LegShape ls;
  ls.length = s.leg;
  ls.radius = 1.2f * s.limb_r;
  ls.foot = stylized ? r.range(0.08f, 0.12f) : r.range(0.09f, 0.12f);
  const float hip_y = s.leg + 0.65f * s.limb_r;
  for (int side : {1, -1})
    add_leg(b, side_name(side), t.pelvis, V3(float(side) * s.hip_w, hip_y, 0), side, 0, ls);
  if (stylized && r.chance(0.6f)) add_ears(b, s, t);
  if (fantastic) add_fantastic_parts(b, s, t);
  return b.finish(to_string(family));
}

Character make_quadruped(uint64_t seed) {
  Builder b(Family::quadruped, seed);
  Rng& r = b.rng;
  const float body = r.range(0.5f, 0.8f), leg = r.range(0.3f, 0.55f);
  const float body_r = r.range(0.08f, 0.14f), hw = 0.65f * body_r;
  const float neck_len = r.range(0.12f, 0.35f), neck_up = r.range(0.5f, 1.1f);
  const float head_len = r.range(0.12f, 0.22f), head_r = r.range(0.06f, 0.09f);
  const int spine_n = r.integer(2, 4), neck_n = r.integer(2, 3), tail_n = r.integer(2, 6);
  const float tail_len = r.range(0.12f, 0.5f), tail_droop = r.range(0.2f, 1.3f);
  const bool ears = r.chance(0.7f);
  const float leg_r = r.range(0.025f, 0.045f);

  const float hip_y = leg + 0.65f * leg_r;
  const int pelvis = b.joint("pelvis", -1, V3(0, hip_y + 0.3f * body_r, -0.5f * body), Part::torso);
  std::vector<int> spine{pelvis};
  for (int k = 1; k <= spine_n; ++k)
    spine.push_back(b.joint("spine_" + std::to_string(k), spine.back(),
                            b.position(pelvis) + V3(0, 0.02f * float(k), body * float(k) / spine_n),
                            Part::torso));
  const int chest = spine.back();
  const V3 neck_dir = V3(0, std::sin(neck_up), std::cos(neck_up));
  const V3 neck_base = b.position(chest) + V3(0, 0.3f * body_r, 0.3f * body_r);
  std::vector<int> neck =
      b.chain(numbered("neck", neck_n), chest,
              line(neck_base, neck_base + neck_len * neck_dir, neck_n - 1), Part::neck);
  const V3 head_p = b.position(neck.back()) + 0.4f * head_r * neck_dir;
  const int head = b.joint("head", neck.back(), head_p, Part::head);
  const int nose = b.joint("nose", head, head_p + V3(0, -0.25f * head_len, head_len), Part::head);
  b.limb(Part::torso, 0, 0, spine);
  b.limb(Part::neck, 0, 0, {neck.begin(), neck.end()});
  b.limb(Part::head, 0, 0, {head, nose});

  TubeOptions o;
  for (int k = 0; k <= spine_n; ++k)
    o.radii.push_back(body_r * (0.9f + 0.15f * std::sin(float(M_PI) * float(k) / spine_n)));
  o.section = {0.85f, 1.0f};
  o.reference = V3::UnitX();
  o.cap = 0.8f;
  o.segments = 20;
  b.tube(spine, o, Part::torso);
  TubeOptions nt;
  std::vector<int> nc{chest};
  nc.insert(nc.end(), neck.begin(), neck.end());
  nc.push_back(head);
  for (size_t k = 0; k < nc.size(); ++k)
    nt.radii.push_back(0.8f * body_r +
                       (0.8f * head_r - 0.8f * body_r) * float(k) / (nc.size() - 1));
  nt.rings_per_bone = 2;
  b.tube(nc, nt, Part::neck);
  EllipsoidOptions skull;
  skull.centre = head_p + V3(0, 0.2f * head_r, 0.1f * head_len);
  skull.radii = V3(0.9f, 0.9f, 1.1f) * head_r;
  skull.joint = head;
  b.ellipsoid(skull, Part::head);
  TubeOptions muzzle;
  muzzle.radii = {0.75f * head_r, 0.45f * head_r};
  muzzle.cap = 0.7f;
  muzzle.rings_per_bone = 3;
  b.tube({head, nose}, muzzle, Part::head);
  if (ears)
    for (int side : {1, -1}) {
      const V3 base = skull.centre + V3(float(side) * 0.5f * head_r, 0.6f * head_r, -0.2f * head_r);
      const V3 dir = V3(float(side) * 0.4f, 1.0f, -0.3f).normalized();
      const auto e = b.chain({side_name(side) + "ear_1", side_name(side) + "ear_2"}, head,
                             {base, base + r.range(0.6f, 1.4f) * head_r * dir}, Part::head);
      TubeOptions et;
      et.radii = {0.35f * head_r, 0.08f * head_r};
      et.section = {1.0f, 0.4f};
      et.reference = V3::UnitX();
      et.cap = 0.5f;
      et.segments = 10;
      b.tube(e, et, Part::head);
    }
  add_tail(b, pelvis, b.position(pelvis) + V3(0, 0.2f * body_r, -0.8f * body_r),
           V3(0, -std::sin(tail_droop), -std::cos(tail_droop)), tail_len, tail_n, 0.35f * body_r);

  LegShape ls;
  ls.length = leg;
  ls.radius = leg_r;
  ls.foot = 1.5f * leg_r;
  for (int front : {1, 0})
    for (int side : {1, -1}) {
      ls.bend = front ? V3::UnitZ() : V3(-V3::UnitZ());
      const V3 hip(float(side) * hw, hip_y, front ? b.position(chest).z() : b.position(pelvis).z());
      add_leg(b, side_name(side) + (front ? "front_" : "hind_"), front ? chest : pelvis, hip, side,
              front ? 0 : 1, ls);
    }
  return b.finish("quadruped");
}

Character make_bird(uint64_t seed) {
  Builder b(Family::bird, seed);
  Rng& r = b.rng;
  const float leg = r.range(0.18f, 0.4f), body_r = r.range(0.1f, 0.16f);
  const float neck_len = r.range(0.1f, 0.35f), head_r = r.range(0.045f, 0.07f);
  const float beak = r.range(0.04f, 0.12f), span = r.range(0.3f, 0.7f);
  const int spine_n = r.integer(1, 2), neck_n = r.integer(2, 5), tail_n = r.integer(1, 3);
  const float leg_r = r.range(0.015f, 0.025f);

  const float hip_y = leg + 0.65f * leg_r;
  const int pelvis =
      b.joint("pelvis", -1, V3(0, hip_y + 0.5f * body_r, -0.2f * body_r), Part::torso);
  std::vector<int> spine{pelvis};
  for (int k = 1; k <= spine_n; ++k)
    spine.push_back(b.joint(
        "spine_" + std::to_string(k), spine.back(),
        b.position(pelvis) + V3(0, 0.5f, 1.0f) * body_r * float(k) / spine_n * 1.5f, Part::torso));
  const int chest = spine.back();
  const V3 c = b.position(chest);
  std::vector<Eigen::Vector3f> np;
  for (int k = 0; k < neck_n; ++k) {  // an S-ish curve, up then forward
    const float t = float(k + 1) / float(neck_n);
    np.push_back(c + V3(0, neck_len * std::sin(1.3f * t), 0.3f * neck_len * std::sin(3.0f * t)));
  }
  const auto neck = b.chain(numbered("neck", neck_n), chest, np, Part::neck);
  const V3 head_p = b.position(neck.back()) + V3(0, 0.5f * head_r, 0);
  const int head = b.joint("head", neck.back(), head_p, Part::head);
  const int tip = b.joint("beak", head, head_p + V3(0, -0.2f * head_r, head_r + beak), Part::head);
  b.limb(Part::torso, 0, 0, spine);
  b.limb(Part::neck, 0, 0, neck);
  b.limb(Part::head, 0, 0, {head, tip});

  TubeOptions o;
  o.radii.assign(spine_n + 1, body_r);
  o.radii.front() = 0.9f * body_r;
  o.radii.back() = 0.85f * body_r;
  o.section = {0.85f, 1.0f};
  o.reference = V3::UnitX();
  o.cap = 1.0f;
  o.segments = 20;
  b.tube(spine, o, Part::torso);
  TubeOptions nt;
  nt.radius = 0.4f * body_r;
  nt.end_radius = 0.7f * head_r;
  nt.rings_per_bone = 2;
  std::vector<int> nc{chest};
  nc.insert(nc.end(), neck.begin(), neck.end());
  nc.push_back(head);
  b.tube(nc, nt, Part::neck);
  EllipsoidOptions skull;
  skull.centre = head_p;
  skull.radii = V3(0.85f, 0.9f, 1.0f) * head_r;
  skull.joint = head;
  b.ellipsoid(skull, Part::head);
  TubeOptions bt;
  bt.radii = {0.45f * head_r, 0.05f * head_r};
  bt.rings_per_bone = 2;
  bt.segments = 10;
  b.tube({head, tip}, bt, Part::head);

  for (int side : {1, -1})
    add_wing(b, chest, c + V3(float(side) * 0.6f * body_r, 0.2f * body_r, -0.3f * body_r), side,
             span, r.range(0.06f, 0.1f));
  add_tail(b, pelvis, b.position(pelvis) + V3(0, 0.1f * body_r, -0.8f * body_r),
           V3(0, r.range(-0.3f, 0.3f), -1), r.range(0.1f, 0.25f), tail_n + 1, 0.6f * body_r,
           V2f(1.0f, 0.25f));

  LegShape ls;
  ls.length = leg;
  ls.radius = leg_r;
  ls.upper = 0.45f;
  ls.foot = r.range(0.05f, 0.09f);
  ls.bend = -V3::UnitZ();
  for (int side : {1, -1})
    add_leg(b, side_name(side), pelvis, V3(float(side) * 0.4f * body_r, hip_y, 0), side, 0, ls);
  return b.finish("bird");
}

}  // namespace skelmo::zoo
