// Motions other than legged gaits: jump, turning without legs, slither and swim (travelling
// waves), flap, and the actions on the spot (idle breathing, look around, wave/reach, strike),
// during which any legs stay planted.
#include <algorithm>
#include <cmath>

#include "skelmo/zoo/plan.h"

namespace skelmo::zoo::detail {
namespace {

// The limbs wave and strike act with: the front arm of one side, and one tentacle drawn from r.
const Limb* front_arm(const Body& b, int side) {
  for (const Limb* l : b.arm_l)
    if (l->side == side && l->index == 0) return l;
  return nullptr;
}
const Limb* random_tentacle(const Body& b, Rng& r) {
  return b.tent_l.empty() ? nullptr : b.tent_l[r.integer(0, int(b.tent_l.size()) - 1)];
}

// The horizontal axis a tentacle curls about: across its first bone's outward direction.
V3 tentacle_axis(const Pose& p, const Limb& tentacle) {
  const V3 out = p.character().skeleton.rest_local[tentacle.joints[1]].translation;
  return V3::UnitY().cross(V3(out.x(), 0, out.z())).normalized();
}

// Actions on the spot start from this: every leg stays at its rest foothold.
Plan planted_plan(const Body& b) {
  Plan plan;
  const std::vector<LegRig>& rigs = b.rigs;
  plan.foot = [rigs](size_t i, float) { return Foot{rigs[i].home, 0.0f}; };
  return plan;
}

// A crouch, a parabolic hop with the arms thrown up, and a landing that sinks and recovers.
Plan jump_plan(const Body& b, Rng& r) {
  const float D = b.D, leg_len = b.leg_len;
  const std::vector<LegRig>& rigs = b.rigs;
  const auto& arm_l = b.arm_l;
  const std::vector<int>& neck = b.neck;
  auto secondary = [&b](Pose& p, float t, float rate) { b.secondary(p, t, rate); };
  Plan plan;
  const float crouch = r.range(0.12f, 0.22f) * leg_len, height = r.range(0.06f, 0.14f);
  const float jump = r.range(0.0f, 0.15f), x0 = r.range(0.3f, 0.4f), x1 = x0 + r.range(0.2f, 0.3f);
  const float arms = r.range(1.0f, 2.2f);
  auto air = [=](float x) {
    return x > x0 && x < x1 ? (x - x0) / (x1 - x0) : (x >= x1 ? 1.0f : 0.0f);
  };
  auto rise = [=](float x) {
    const float s = air(x);
    return s > 0 && s < 1 ? 4 * height * s * (1 - s) : 0.0f;
  };
  auto sink = [=](float x) {
    return crouch * (x < x1 ? window(x, 0.02f, x0 - 0.05f, x0 - 0.03f, x0)
                            : 0.8f * window(x, x1, x1 + 0.08f, x1 + 0.1f, 0.97f));
  };
  plan.offset = [=](float t) {
    const float x = t / D;
    return V3(0, rise(x) - sink(x), jump * (smooth(air(x)) - 0.5f));
  };
  plan.tilt = [=](float t) {
    return turn(0.25f * sink(t / D) / std::max(crouch, 1e-4f), V3::UnitX());
  };
  plan.overlay = [=](Pose& p, float t) {
    const float x = t / D, up = std::sin(float(M_PI) * air(x));
    secondary(p, t, 1.0f);
    for (const Limb* l : arm_l)
      p.local[l->joints[1]] = turn(float(l->side) * arms * up, V3::UnitZ()) *
                              turn(0.6f * sink(x) / std::max(crouch, 1e-4f), V3::UnitX());
    for (int j : neck) p.local[j] = turn(-0.2f * up / neck.size(), V3::UnitX());
  };
  plan.foot = [=](size_t i, float t) {
    const float x = t / D, s = air(x);
    V3 f = rigs[i].home + V3(0, 0, jump * (smooth(s) - 0.5f));
    f.y() += s > 0 && s < 1 ? rise(x) * 0.9f + 0.3f * crouch * std::sin(float(M_PI) * s) : 0.0f;
    return Foot{f, 0.0f};
  };
  return plan;
}

// No legs: the body turns and bends into the turn.
Plan legless_turn_plan(const Body& b, Rng& r) {
  const float D = b.D;
  const auto &spine_l = b.spine_l, &fin_l = b.fin_l, &tent_l = b.tent_l;
  auto secondary = [&b](Pose& p, float t, float rate) { b.secondary(p, t, rate); };
  Plan plan;
  const float total = (r.chance(0.5f) ? 1.0f : -1.0f) * r.range(0.8f, 1.6f);
  const float freq = r.range(0.8f, 1.6f), amp = r.range(0.1f, 0.25f);
  plan.yaw = [=](float t) { return total * smooth(t / D); };
  plan.overlay = [=](Pose& p, float t) {
    const float rate = total * 6 * (t / D) * (1 - t / D);  // d smooth / dx
    secondary(p, t, freq);
    for (const Limb* l : spine_l) {
      const int n = int(l->joints.size());
      bend_chain(p, l->joints, V3::UnitY(), [&](int k) {
        return k == 0 ? 0.0f : 0.3f * rate / n + amp * std::sin(kTau * freq * t - 0.8f * k) / n;
      });
    }
    for (const Limb* l : tent_l)
      bend_chain(p, l->joints, V3::UnitY(),
                 [&](int k) { return -0.15f * rate * (k + 1) / l->joints.size(); });
    for (const Limb* l : fin_l)
      bend_chain(p, l->joints, V3::UnitY(), [&](int) { return amp * std::sin(kTau * freq * t); });
  };
  return plan;
}

// Slither and swim: a wave travelling down the body while it moves forward; tentacled creatures
// jet in pulses instead, contracting and spreading their tentacles.
Plan travelling_wave_plan(const Body& b, Rng& r) {
  const Family fam = b.fam;
  const float D = b.D;
  const auto &spine_l = b.spine_l, &tail_l = b.tail_l, &fin_l = b.fin_l, &tent_l = b.tent_l;
  auto secondary = [&b](Pose& p, float t, float rate) { b.secondary(p, t, rate); };
  Plan plan;
  const bool fish = fam == Family::fish;
  const float freq = r.range(0.8f, 1.8f) * (fish ? 1.5f : 1.0f), amp = r.range(0.15f, 0.35f);
  const float wavelength = r.range(0.8f, 1.4f);  // joints per radian of phase, scaled below
  const float v = r.range(0.1f, 0.28f);
  plan.offset = [=](float t) {
    if (fam == Family::tentacled) {  // jet pulses: up and forward while contracting
      const float pulse = t * freq * 0.7f;
      return V3(
          0,
          0.1f * (pulse - std::sin(kTau * pulse) / kTau) / std::max(1.0f, freq * 0.7f * D) * 2.0f -
              0.05f,
          0.5f * v * (t - 0.5f * D));
    }
    return V3(0, fish ? 0.02f * std::sin(kTau * 0.5f * t) : 0.0f, v * (t - 0.5f * D));
  };
  plan.yaw = [=](float t) { return fish ? 0.3f * amp * std::sin(kTau * freq * t) : 0.0f; };
  plan.overlay = [=](Pose& p, float t) {
    secondary(p, t, freq);
    for (const Limb* l : spine_l) {
      const int n = int(l->joints.size());
      // Front chains (towards the head) bend one way, tail chains the other, so the wave
      // travels from head to tail as one curve.
      bend_chain(p, l->joints, V3::UnitY(), [&](int k) {
        if (k == 0) return 0.0f;
        const float w = fish ? std::pow(float(k) / n, 1.2f) * 2.0f : 1.0f;
        return amp * w / std::sqrt(float(n)) * std::sin(kTau * freq * t + float(k) / wavelength);
      });
    }
    for (const Limb* l : tail_l)
      if (!fish) {
        const int n = int(l->joints.size());
        bend_chain(p, l->joints, V3::UnitY(), [&](int k) {
          return -amp / std::sqrt(float(n)) * std::sin(kTau * freq * t - float(k + 1) / wavelength);
        });
      }
    for (const Limb* l : fin_l) {
      if (l->side != 0)
        p.local[l->joints[0]] =
            turn(float(l->side) * 0.4f * std::sin(kTau * freq * t), V3::UnitZ());
      else
        bend_chain(p, l->joints, V3::UnitY(),
                   [&](int k) { return 0.3f * amp * std::sin(kTau * freq * t - k - 2.0f); });
    }
    for (const Limb* l : tent_l) {  // contract and spread
      const V3 out = (p.character().skeleton.rest_local[l->joints.back()].translation +
                      p.character().skeleton.rest_local[l->joints[1]].translation);
      const V3 axis = V3::UnitY().cross(V3(out.x(), 0, out.z())).normalized();
      const float c = 0.5f - 0.5f * std::cos(kTau * freq * 0.7f * t);
      bend_chain(p, l->joints, axis, [&](int k) { return (k == 0 ? 0.5f : 0.15f) * (c - 0.3f); });
    }
  };
  return plan;
}

// Wings (or arms, without wings) beat while the body rises; tail and neck follow, legs tuck.
Plan flap_plan(const Body& b, Rng& r) {
  const float D = b.D;
  const auto &arm_l = b.arm_l, &wing_l = b.wing_l, &tail_l = b.tail_l;
  const std::vector<int>& neck = b.neck;
  Plan plan;
  const float freq = r.range(2.0f, 3.5f), amp = r.range(0.5f, 0.9f), rise = r.range(0.05f, 0.15f);
  plan.offset = [=](float t) {
    return V3(0, rise * smooth(t / D) + 0.015f * std::sin(kTau * freq * t), 0);
  };
  const auto flappers = wing_l.empty() ? arm_l : wing_l;
  plan.overlay = [=](Pose& p, float t) {
    for (const Limb* l : flappers) {
      const size_t first = wing_l.empty() ? 1 : 0;  // arms flap from the upper arm
      for (size_t k = first; k < l->joints.size() && k < first + 3; ++k) {
        const float a =
            (k == first ? amp : 0.3f * amp) * std::sin(kTau * freq * t - 0.6f * (k - first));
        p.local[l->joints[k]] =
            turn(float(l->side) * a, V3::UnitZ()) *
            turn(float(l->side) * 0.2f * std::cos(kTau * freq * t), V3::UnitY());
      }
    }
    for (const Limb* l : tail_l)
      bend_chain(p, l->joints, V3::UnitX(), [&](int) { return 0.1f * std::sin(kTau * freq * t); });
    for (int j : neck) p.local[j] = turn(-0.05f * std::sin(kTau * freq * t), V3::UnitX());
    for (const Limb* l : p.character().limbs_of(Part::leg)) {  // legs tuck
      const float tuck = smooth(2 * t / D);
      p.local[l->joints[l->contact - 2]] = turn(0.6f * tuck, V3::UnitX());
      p.local[l->joints[l->contact - 1]] = turn(-1.0f * tuck, V3::UnitX());
    }
  };
  return plan;
}

// On the spot: breathing moves the spine, arms, neck, tentacles and fins.
Plan idle_plan(const Body& b, Rng& r, float lower) {
  const auto &arm_l = b.arm_l, &fin_l = b.fin_l, &tent_l = b.tent_l;
  const std::vector<int>&spine = b.spine, &neck = b.neck;
  const float breath = b.breath, phase0 = b.phase0;
  auto secondary = [&b](Pose& p, float t, float rate) { b.secondary(p, t, rate); };
  Plan plan = planted_plan(b);
  const float amp = r.range(0.04f, 0.08f);
  plan.offset = [=](float t) {
    return V3(0, -lower - 0.004f * (1 - std::cos(kTau * t / breath)), 0);
  };
  plan.overlay = [=](Pose& p, float t) {
    const float b = std::sin(kTau * t / breath + phase0);
    secondary(p, t, 0.3f);
    for (int j : spine) p.local[j] = turn(-amp * b / spine.size(), V3::UnitX());
    for (const Limb* l : arm_l)
      p.local[l->joints[1]] = turn(float(l->side) * 0.5f * amp * (1 + b), V3::UnitZ());
    for (int j : neck) p.local[j] = turn(0.5f * amp * b / neck.size(), V3::UnitX());
    for (const Limb* l : tent_l)
      bend_chain(p, l->joints, V3::UnitY(),
                 [&](int k) { return 0.08f * std::sin(kTau * t / breath * 2 - k + l->index); });
    for (const Limb* l : fin_l)
      bend_chain(p, l->joints, V3::UnitY(), [&](int k) { return 0.1f * std::sin(kTau * t - k); });
  };
  return plan;
}

// On the spot: the head (and a snake's front) yaws and pitches, the spine turns a little along.
Plan look_around_plan(const Body& b, Rng& r, float lower) {
  const Family fam = b.fam;
  const std::vector<int>&spine = b.spine, &neck = b.neck;
  auto secondary = [&b](Pose& p, float t, float rate) { b.secondary(p, t, rate); };
  Plan plan = planted_plan(b);
  const float ya = r.range(0.4f, 1.0f), pa = r.range(0.1f, 0.35f);
  const float f1 = r.range(0.3f, 0.7f), f2 = r.range(0.4f, 0.9f), p2 = r.range(0.0f, kTau);
  plan.offset = [=](float) { return V3(0, -lower, 0); };
  plan.overlay = [=](Pose& p, float t) {
    secondary(p, t, 0.4f);
    const float yaw = ya * std::sin(kTau * f1 * t), pitch = pa * std::sin(kTau * f2 * t + p2);
    std::vector<int> chain = neck;
    if (fam == Family::snake && spine.size() > 3)
      chain.insert(chain.begin(), spine.end() - 3, spine.end());
    for (int j : chain)
      p.local[j] = turn(yaw / chain.size(), V3::UnitY()) * turn(pitch / chain.size(), V3::UnitX());
    for (int j : spine) p.local[j] = turn(0.1f * yaw / spine.size(), V3::UnitY()) * p.local[j];
  };
  return plan;
}

// On the spot: one front arm raised and waving (or one tentacle), the head turned towards it.
Plan wave_plan(const Body& b, Rng& r, float lower) {
  const float D = b.D;
  const std::vector<int>& neck = b.neck;
  auto secondary = [&b](Pose& p, float t, float rate) { b.secondary(p, t, rate); };
  Plan plan = planted_plan(b);
  const int side = r.chance(0.5f) ? 1 : -1;
  const float raise = r.range(1.8f, 2.6f), freq = r.range(1.2f, 2.5f), amp = r.range(0.3f, 0.6f);
  const float start = r.range(0.0f, 0.15f);
  plan.offset = [=](float) { return V3(0, -lower, 0); };
  const Limb* arm = front_arm(b, side);
  const Limb* tentacle = random_tentacle(b, r);
  plan.overlay = [=](Pose& p, float t) {
    const float w = window(t / D, start, start + 0.25f, 0.8f, 0.99f);
    const float osc = std::sin(kTau * freq * t);
    secondary(p, t, 0.5f);
    if (arm) {
      p.local[arm->joints[1]] =
          turn(float(side) * raise * w, V3::UnitZ()) * turn(-0.3f * w, V3::UnitX());
      p.local[arm->joints[2]] = turn(float(side) * (0.3f + amp * osc) * w, V3::UnitZ());
    }
    if (tentacle)
      bend_chain(p, tentacle->joints, tentacle_axis(p, *tentacle), [&](int k) {
        return -w * (k == 0 ? 0.9f : 0.25f) + 0.3f * w * std::sin(kTau * freq * t - k);
      });
    for (int j : neck) p.local[j] = turn(-float(side) * 0.3f * w / neck.size(), V3::UnitY());
  };
  return plan;
}

// On the spot: a wind-up, then a punch with a front arm or a thrust of the head (and a lash of
// one tentacle); bugs rear up on their front legs, legless bodies lunge.
Plan strike_plan(const Body& b, Rng& r, float lower) {
  const Family fam = b.fam;
  const float D = b.D, leg_len = b.leg_len;
  const std::vector<LegRig>& rigs = b.rigs;
  const bool bug = b.bug;
  const auto& fin_l = b.fin_l;
  const std::vector<int>&spine = b.spine, &neck = b.neck;
  auto secondary = [&b](Pose& p, float t, float rate) { b.secondary(p, t, rate); };
  Plan plan = planted_plan(b);
  const int side = r.chance(0.5f) ? 1 : -1;
  const float power = r.range(0.7f, 1.2f), lunge = r.range(0.02f, 0.06f);
  auto curve = [=](float x) {
    return -0.35f * window(x, 0.05f, 0.3f, 0.35f, 0.42f) + window(x, 0.35f, 0.45f, 0.6f, 0.95f);
  };
  plan.offset = [=](float t) {
    const float w = std::max(0.0f, curve(t / D));
    const float forward =
        rigs.empty() || bug ? (fam == Family::fish ? 4.0f : 1.0f) * lunge * w : 0.3f * lunge * w;
    return V3(0, -lower - (rigs.empty() ? 0.0f : 0.05f * leg_len * w), forward);
  };
  plan.tilt = [=](float t) {
    const float w = curve(t / D);
    return turn((bug ? -0.25f : 0.1f) * w * power, V3::UnitX());
  };
  const Limb* arm = front_arm(b, side);
  const Limb* tentacle = random_tentacle(b, r);
  plan.overlay = [=](Pose& p, float t) {
    const float w = curve(t / D), wp = std::max(0.0f, w), wm = std::max(0.0f, -w);
    secondary(p, t, 0.5f);
    if (arm) {  // a punch
      p.local[arm->joints[1]] = turn(-1.5f * power * wp + 0.8f * wm, V3::UnitX()) *
                                turn(-float(side) * 0.6f * wp, V3::UnitZ());
      p.local[arm->joints[2]] = turn(-1.8f * wm - 0.2f * wp, V3::UnitX());
      for (int j : spine) p.local[j] = turn(-float(side) * 0.4f * w / spine.size(), V3::UnitY());
    } else {  // a thrust of the head
      const float a = (fam == Family::bird ? 0.6f : 0.3f) * power;
      for (int j : neck) p.local[j] = turn(a * w, V3::UnitX());
      if (fam == Family::snake)
        for (size_t k = spine.size() > 4 ? spine.size() - 4 : 0; k < spine.size(); ++k)
          p.local[spine[k]] = turn(-0.25f * wm + 0.1f * wp, V3::UnitX()) * p.local[spine[k]];
    }
    if (tentacle)
      bend_chain(p, tentacle->joints, tentacle_axis(p, *tentacle),
                 [&](int k) { return (k == 0 ? -1.2f : 0.2f) * w * power; });
    for (const Limb* l : fin_l)
      bend_chain(p, l->joints, V3::UnitY(),
                 [&](int k) { return 0.4f * wp * std::sin(kTau * 3 * t - k); });
  };
  if (bug) {  // rear up on the front legs
    plan.foot = [=](size_t i, float t) {
      const float w = std::max(0.0f, curve(t / D));
      V3 f = rigs[i].home;
      if (rigs[i].limb->index == 0) f += w * leg_len * V3(0, 0.5f * power, 0.25f);
      return Foot{f, 0.0f};
    };
  }
  return plan;
}

}  // namespace

Plan action_plan(const Body& b, Rng& r) {
  // Actions on the spot: legs stay planted while the body moves, lowered by this much.
  const float lower = 0.04f * b.leg_len;
  switch (b.kind) {
    case MotionKind::jump:
      return jump_plan(b, r);
    case MotionKind::turn:
      return legless_turn_plan(b, r);
    case MotionKind::slither:
    case MotionKind::swim:
      return travelling_wave_plan(b, r);
    case MotionKind::flap:
      return flap_plan(b, r);
    case MotionKind::idle:
      return idle_plan(b, r, lower);
    case MotionKind::look_around:
      return look_around_plan(b, r, lower);
    case MotionKind::wave:
      return wave_plan(b, r, lower);
    default:  // strike, and a legged gait asked of a character without legs
      return strike_plan(b, r, lower);
  }
}

}  // namespace skelmo::zoo::detail
