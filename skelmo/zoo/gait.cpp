// Legged gaits (walk, trot, gallop, crawl, turn): footholds from the root's trajectory and leg
// phase offsets, swing arcs between them, and the body sunk just enough that every stance foot
// stays in reach, so IK keeps it exactly still.
#include <algorithm>
#include <cmath>

#include "skelmo/zoo/plan.h"

namespace skelmo::zoo::detail {
namespace {

// Footholds of a gait: stance k of leg i is centred at time (k - phase) * cycle + duty * cycle / 2,
// where the foot sits at the rest foot's place relative to the root, moved and turned with it.
Foot gait_foot(const Plan& plan, const LegRig& leg, const Gait& g, const V3& rest_root, size_t i,
               float t) {
  auto hold = [&](float k) {
    const float tm = (k - g.phase[i]) * g.cycle + 0.5f * g.duty * g.cycle;
    const float yaw = plan.yaw(tm);
    V3 f = rest_root + plan.offset(tm) + yaw_q(yaw) * (leg.home - rest_root);
    f.y() = leg.home.y();
    return Foot{f, yaw};
  };
  const float u = t / g.cycle + g.phase[i], k = std::floor(u), p = u - k;
  const Foot a = hold(k);
  if (p < g.duty) return a;
  const Foot b = hold(k + 1);
  const float s = (p - g.duty) / (1 - g.duty), e = smooth(s);
  Foot f{a.position + e * (b.position - a.position), a.yaw + e * (b.yaw - a.yaw)};
  f.position.y() += g.lift * std::sin(float(M_PI) * s);
  return f;
}

// How far the body must sink for every stance foot to stay in reach: the foot strays up to half a
// stance's travel from its rest place.
float gait_lowering(const std::vector<LegRig>& rigs, const Plan& plan, const Gait& g,
                    const V3& rest_root, float roll, float pitch) {
  float lower = 0;
  for (size_t i = 0; i < rigs.size(); ++i) {
    const LegRig& r = rigs[i];
    const float stride = (gait_foot(plan, r, g, rest_root, i, g.cycle).position -
                          gait_foot(plan, r, g, rest_root, i, 0.0f).position)
                             .norm();
    const V3 h = r.home - r.hip;
    const float horizontal = std::hypot(h.x(), h.z()) + 0.5f * g.duty * stride;
    const float reach = 0.92f * (r.l1 + r.l2);
    const float height = std::sqrt(std::max(0.0f, reach * reach - horizontal * horizontal));
    // Body roll and pitch raise a hip by up to its lever arm times the angle.
    const V3 arm = r.hip - rest_root;
    lower = std::max(lower, -h.y() - height + std::abs(roll * arm.x()) + std::abs(pitch * arm.z()));
  }
  return lower;
}

// Timing per family and kind: the gait's cycle and duty factor, and stride and lift as shares of
// the leg length (the plan turns them into speed and swing height).
struct GaitTiming {
  Gait gait;
  float stride_f = 0.6f, lift_f = 0.12f;
};

GaitTiming gait_timing(const Body& b, Rng& r) {
  const MotionKind kind = b.kind;
  const Family fam = b.fam;
  const bool bug = b.bug;
  GaitTiming timing;
  Gait& g = timing.gait;
  if (kind == MotionKind::walk || kind == MotionKind::turn) {
    g.cycle = bug ? r.range(0.45f, 0.7f) : r.range(0.9f, 1.2f);
    g.duty = fam == Family::quadruped ? 0.7f : (bug ? 0.55f : 0.62f);
    timing.stride_f = r.range(0.45f, 0.75f);
    timing.lift_f = r.range(0.08f, 0.15f);
  } else if (kind == MotionKind::trot) {
    g.cycle = r.range(0.55f, 0.75f);
    g.duty = fam == Family::quadruped ? 0.5f : 0.4f;
    timing.stride_f = r.range(0.6f, 0.9f);
    timing.lift_f = r.range(0.15f, 0.22f);
  } else if (kind == MotionKind::gallop) {
    g.cycle = r.range(0.42f, 0.55f);
    g.duty = 0.38f;
    timing.stride_f = r.range(0.7f, 1.0f);
    timing.lift_f = r.range(0.18f, 0.28f);
  } else {  // crawl
    g.cycle = r.range(0.7f, 1.1f);
    g.duty = 0.75f;
    timing.stride_f = r.range(0.3f, 0.5f);
    timing.lift_f = r.range(0.1f, 0.18f);
  }
  return timing;
}

// Leg l's phase offset in [0, 1): the footfall pattern of the family and kind.
float leg_phase(const Body& b, const Limb& l) {
  const MotionKind kind = b.kind;
  const bool left = l.side > 0;
  float ph = 0;
  if (b.fam == Family::quadruped) {
    const bool front = l.index == 0;
    if (kind == MotionKind::trot)
      ph = (front == left) ? 0.0f : 0.5f;
    else if (kind == MotionKind::gallop)
      ph = front ? (left ? 0.5f : 0.6f) : (left ? 0.0f : 0.1f);
    else
      ph = front ? (left ? 0.25f : 0.75f) : (left ? 0.0f : 0.5f);  // lateral sequence walk
  } else if (b.bug) {
    const int pairs = int(b.rigs.size() / 2);
    if (kind == MotionKind::crawl)  // metachronal: a wave from the back to the front
      ph = float(pairs - 1 - l.index) / float(pairs) + (left ? 0.0f : 0.5f);
    else  // tripod (insects) or alternating tetrapod (spiders)
      ph = ((l.index + (left ? 0 : 1)) % 2) * 0.5f;
  } else {
    ph = left ? 0.0f : 0.5f;
  }
  return ph - std::floor(ph);
}

// Arms swing against the legs, the spine sways and pitches, the head nods; draws the swing sizes
// from r. cyc: the gait cycle (s); pitch: the body's pitch amplitude (radians).
std::function<void(Pose&, float)> gait_overlay(const Body& b, Rng& r, float cyc, float pitch) {
  const MotionKind kind = b.kind;
  const Family fam = b.fam;
  const auto& arm_l = b.arm_l;
  const std::vector<int>&spine = b.spine, &neck = b.neck;
  const float sway = b.sway;
  auto secondary = [&b](Pose& p, float t, float rate) { b.secondary(p, t, rate); };
  const float arm_amp = (kind == MotionKind::trot ? 1.6f : 1.0f) * r.range(0.2f, 0.45f);
  const float elbow = (kind == MotionKind::trot ? 1.8f : 1.0f) * r.range(0.15f, 0.5f);
  const float nod = r.range(0.02f, 0.08f) * sway;
  return [=](Pose& p, float t) {
    const float ph = t / cyc;
    secondary(p, t, 1.0f / cyc);
    for (const Limb* l : arm_l) {  // arms swing against the legs on their side
      const float a = -arm_amp * std::cos(kTau * (ph + (l->side > 0 ? 0.5f : 0.0f)));
      p.local[l->joints[1]] = turn(a, V3::UnitX()) * p.local[l->joints[1]];
      p.local[l->joints[2]] = turn(-elbow, V3::UnitX()) * p.local[l->joints[2]];
    }
    for (size_t k = 0; k < spine.size(); ++k)
      p.local[spine[k]] =
          turn(0.05f * sway * std::sin(kTau * ph) / spine.size(), V3::UnitY()) *
          turn(pitch * 1.5f * std::sin(kTau * ph + 1.0f) / spine.size(), V3::UnitX());
    // Birds bob the head, others nod a little (twice per cycle).
    const float amp = fam == Family::bird ? 3.0f * nod : nod;
    for (size_t k = 0; k < neck.size(); ++k)
      p.local[neck[k]] =
          turn(amp * std::sin(2 * kTau * ph) / neck.size(), V3::UnitX()) * p.local[neck[k]];
  };
}

}  // namespace

Body::Body(const Character& character, MotionKind kind_, Rng& r, int frames, float fps)
    : c(character), kind(kind_), fam(character.family) {
  D = float(std::max(frames - 1, 1)) / fps;
  rest_root = c.skeleton.rest_local[0].translation;
  rigs = leg_rigs(c);
  for (const LegRig& g : rigs) leg_len += (g.l1 + g.l2) / float(rigs.size());
  bug = fam == Family::insect || fam == Family::spider;
  spine_l = c.limbs_of(Part::torso), neck_l = c.limbs_of(Part::neck);
  head_l = c.limbs_of(Part::head), arm_l = c.limbs_of(Part::arm);
  wing_l = c.limbs_of(Part::wing), tail_l = c.limbs_of(Part::tail);
  fin_l = c.limbs_of(Part::fin), tent_l = c.limbs_of(Part::tentacle);
  if (!spine_l.empty())
    for (int j : spine_l[0]->joints)
      if (j != 0) spine.push_back(j);
  if (!neck_l.empty()) neck = neck_l[0]->joints;
  head = head_l.empty() ? -1 : head_l[0]->joints[0];
  if (std::find(neck.begin(), neck.end(), head) == neck.end() && head > 0) neck.push_back(head);
  sway = r.range(0.5f, 1.5f), tail_amp = r.range(0.1f, 0.35f);
  breath = r.range(2.5f, 4.0f), phase0 = r.range(0.0f, kTau);
  fold = r.range(0.9f, 1.3f);
}

void Body::secondary(Pose& p, float t, float rate) const {
  for (const Limb* l : tail_l)  // a travelling sway
    bend_chain(p, l->joints, V3::UnitY(), [&](int k) {
      return tail_amp / std::sqrt(float(l->joints.size())) *
             std::sin(kTau * rate * t - 0.7f * k + phase0);
    });
  for (const Limb* l : wing_l)  // folded along the body
    if (!l->joints.empty()) {
      p.local[l->joints[0]] = turn(float(l->side) * 0.5f * fold, V3::UnitY()) *
                              turn(-float(l->side) * fold, V3::UnitZ());
      if (l->joints.size() > 1)
        p.local[l->joints[1]] = turn(float(l->side) * 1.2f * fold, V3::UnitY());
    }
}

Plan gait_plan(const Body& b, Rng& r) {
  const MotionKind kind = b.kind;
  const float D = b.D, leg_len = b.leg_len;
  const V3 rest_root = b.rest_root;
  const std::vector<LegRig>& rigs = b.rigs;
  const bool bug = b.bug;
  Plan plan;
  const GaitTiming timing = gait_timing(b, r);
  Gait g = timing.gait;
  g.phase.assign(rigs.size(), 0.0f);
  for (size_t i = 0; i < rigs.size(); ++i) g.phase[i] = leg_phase(b, *rigs[i].limb);
  g.lift = timing.lift_f * leg_len;
  // Speed from the stride, capped so the character moves at most ~0.5 units over 40 frames at
  // 24 fps.
  float v = timing.stride_f * leg_len / g.cycle;
  v = std::min(v, 0.5f / (39.0f / 24.0f));
  float omega = 0;
  if (kind == MotionKind::turn) {
    v = 0;
    omega = (r.chance(0.5f) ? 1.0f : -1.0f) * r.range(0.8f, 1.5f) / D;
  }
  const float bob = r.range(0.0f, 0.03f) * leg_len, roll = bug ? 0.0f : r.range(0.0f, 0.06f);
  const float pitch = kind == MotionKind::gallop ? r.range(0.04f, 0.1f) : 0.0f;
  plan.yaw = [=](float t) { return omega * t; };
  plan.offset = [=](float t) { return V3(0, 0, v * (t - 0.5f * D)); };
  const float lower = gait_lowering(rigs, plan, g, rest_root, roll, 2.5f * pitch) + 0.01f * leg_len;
  const float cyc = g.cycle;
  plan.offset = [=](float t) {
    const float b = -bob * 0.5f * (1 - std::cos(2 * kTau * t / cyc));
    return V3(0, -lower + b, v * (t - 0.5f * D));
  };
  plan.tilt = [=](float t) {
    return turn(roll * std::sin(kTau * t / cyc), V3::UnitZ()) *
           turn(pitch * std::sin(kTau * t / cyc), V3::UnitX());
  };
  plan.overlay = gait_overlay(b, r, cyc, pitch);
  plan.foot = [=](size_t i, float t) { return gait_foot(plan, rigs[i], g, rest_root, i, t); };
  return plan;
}

}  // namespace skelmo::zoo::detail
