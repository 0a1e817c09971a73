#include "skelmo/core/config.h"

#include <cstdio>

namespace skelmo {
namespace {

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

}  // namespace

std::string Rule::text() const {
  if (std::isinf(hi)) return std::string("must be ") + (lo_open ? "> " : ">= ") + number(lo);
  if (std::isinf(lo)) return std::string("must be ") + (hi_open ? "< " : "<= ") + number(hi);
  return "must be in " + std::string(lo_open ? "(" : "[") + number(lo) + ", " + number(hi) +
         (hi_open ? ")" : "]");
}

std::vector<ConfigProblem> validate(const Config& c) {
  std::vector<ConfigProblem> problems;
  auto require = [&](bool ok, const char* key, const std::string& message) {
    if (!ok) problems.push_back({key, message});
  };
  const auto& m = c.model;
  require(m.dim % m.heads == 0, "model.dim",
          std::to_string(m.dim) + " must be divisible by model.heads (" + std::to_string(m.heads) +
              ")");
  require(
      m.dim % m.injection.heads == 0, "model.injection.heads",
      std::to_string(m.injection.heads) + " must divide model.dim (" + std::to_string(m.dim) + ")");
  require(m.temporal_window % 2 == 1, "model.temporal_window",
          std::to_string(m.temporal_window) + " must be odd (a window centred on each frame)");
  if (m.video.backbone == Backbone::dinov2) {
    require(m.video.patch == 14, "model.video.patch",
            "dinov2 needs patch 14, not " + std::to_string(m.video.patch));
  }
  require(c.data.image_size % m.video.patch == 0, "data.image_size",
          std::to_string(c.data.image_size) + " must be a multiple of model.video.patch (" +
              std::to_string(m.video.patch) + ")");
  require(c.data.view_size % m.video.patch == 0, "data.view_size",
          std::to_string(c.data.view_size) + " must be a multiple of model.video.patch (" +
              std::to_string(m.video.patch) + ")");

  const auto& d = c.diffusion;
  if (d.schedule == Schedule::linear) {
    require(d.beta_start < d.beta_end, "diffusion.beta_start",
            "must be below diffusion.beta_end for the linear schedule");
  }
  const std::string T = " must not exceed diffusion.steps (" + std::to_string(d.steps) + ")";
  require(c.sample.steps <= d.steps, "sample.steps", std::to_string(c.sample.steps) + T);
  require(c.eval.steps <= d.steps, "eval.steps", std::to_string(c.eval.steps) + T);
  require(c.train.val_steps <= d.steps, "train.val_steps", std::to_string(c.train.val_steps) + T);
  require(c.train.warmup_steps <= c.train.steps, "train.warmup_steps",
          "must not exceed train.steps (" + std::to_string(c.train.steps) + ")");
  require(c.sample.guidance == 1.0 || d.cond_dropout > 0.0, "sample.guidance",
          "needs a model trained with diffusion.cond_dropout > 0");
  require(d.patch_dropout == 0.0 || c.model.tracks, "diffusion.patch_dropout",
          "needs model.tracks: the samples it drops the patches of keep only their tracks");
  require(!c.sample.tracks_alone || d.patch_dropout > 0.0, "sample.tracks_alone",
          "needs a model trained with diffusion.patch_dropout > 0");
  require(!c.sample.searched_tracks || c.data.clip_tracks, "sample.searched_tracks",
          "needs data.clip_tracks: it replaces the tracks of the whole clip");
  require(!c.data.clip_tracks || c.model.tracks, "data.clip_tracks",
          "needs model.tracks: it says where the point tracks start");
  require(!c.model.heading || c.model.tracks, "model.heading",
          "needs model.tracks: the heading is fitted to the point tracks");
  return problems;
}

}  // namespace skelmo
