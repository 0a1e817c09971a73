#include "skelmo/train/checkpoint.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>

#include "skelmo/core/build_info.h"
#include "skelmo/core/checksum.h"
#include "skelmo/core/config_io.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"

namespace skelmo::train {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFormat = "skelmo-checkpoint";

std::string first_line(const std::string& text) {
  return text.substr(0, text.find('\n'));
}

// Parameter and buffer shapes by name, to catch a load that would silently reshape.
std::map<std::string, std::vector<int64_t>> shapes(const torch::nn::Module& module) {
  std::map<std::string, std::vector<int64_t>> out;
  for (const auto& p : module.named_parameters()) out[p.key()] = p.value().sizes().vec();
  for (const auto& b : module.named_buffers()) out[b.key()] = b.value().sizes().vec();
  return out;
}

// Moves AdamW's moment estimates to the parameters' device (they are read onto the CPU).
void move_optimizer_state(torch::optim::Optimizer& optimizer) {
  const auto& groups = optimizer.param_groups();
  if (groups.empty() || groups[0].params().empty()) return;
  const auto device = groups[0].params()[0].device();
  for (auto& entry : optimizer.state())
    if (auto* s = dynamic_cast<torch::optim::AdamWParamState*>(entry.second.get())) {
      s->exp_avg(s->exp_avg().to(device));
      s->exp_avg_sq(s->exp_avg_sq().to(device));
      if (s->max_exp_avg_sq().defined()) s->max_exp_avg_sq(s->max_exp_avg_sq().to(device));
    }
}

}  // namespace

nlohmann::json TrainState::to_json() const {
  return {{"step", step},
          {"epoch", epoch},
          {"data", data},
          {"best_mpjpe", std::isfinite(best_mpjpe) ? nlohmann::json(best_mpjpe) : nullptr},
          {"best_step", best_step},
          {"train_seconds", train_seconds},
          {"world_size", world_size}};
}

TrainState TrainState::from_json(const nlohmann::json& j) {
  try {
    TrainState s;
    s.step = j.at("step").get<int64_t>();
    s.epoch = j.at("epoch").get<int64_t>();
    s.data = j.at("data");
    if (!j.at("best_mpjpe").is_null()) s.best_mpjpe = j.at("best_mpjpe").get<double>();
    s.best_step = j.at("best_step").get<int64_t>();
    s.train_seconds = j.value("train_seconds", 0.0);  // absent in the first trainer's checkpoints
    s.world_size = j.at("world_size").get<int>();
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("training state: ") + e.what());
  }
}

void save_checkpoint(const std::string& path, const CheckpointContents& c) {
  TORCH_CHECK(c.config && c.state && c.model, "save_checkpoint: config, state and model needed");
  torch::serialize::OutputArchive archive;
  archive.write("format", c10::IValue(std::string(kFormat)));
  archive.write("version", c10::IValue(int64_t(kCheckpointVersion)));
  archive.write("config", c10::IValue(dump_config(*c.config, {"SkelMo checkpoint at step " +
                                                                  std::to_string(c.state->step),
                                                              "git " + build_info().git_commit})));
  archive.write("state", c10::IValue(c.state->to_json().dump()));
  {
    auto generator = at::detail::getDefaultCPUGenerator();
    std::lock_guard<std::mutex> lock(generator.mutex());
    archive.write("rng", generator.get_state());
  }
  torch::serialize::OutputArchive model;
  c.model->save(model);
  archive.write("model", model);
  if (c.ema) {
    torch::serialize::OutputArchive ema;
    c.ema->save(ema);
    archive.write("ema", ema);
  }
  if (c.optimizer) {
    torch::serialize::OutputArchive optimizer;
    c.optimizer->save(optimizer);
    archive.write("optimizer", optimizer);
  }
  // Serialized in memory first: torch's file writer throws from its destructor when a write
  // fails (a full disk), which ends the process; our writer reports it and renames nothing.
  std::ostringstream bytes;
  archive.save_to(bytes);
  write_file_atomic(path, bytes.str());
}

CheckpointFile::CheckpointFile(const std::string& path) : path_(path) {
  if (!fs::is_regular_file(path)) throw InputError("checkpoint '" + path + "': no such file");
  // torch's reader does not check the zip's CRC-32s: a flipped bit would load as another weight.
  verify_zip_checksums(path, "checkpoint");
  std::string yaml, state;
  try {
    archive_.load_from(path, torch::Device(torch::kCPU));
    c10::IValue format, version, config, text;
    archive_.read("format", format);
    if (!format.isString() || format.toStringRef() != kFormat)
      throw InputError("checkpoint '" + path + "': not a SkelMo checkpoint");
    archive_.read("version", version);
    if (!version.isInt() || version.toInt() != kCheckpointVersion)
      throw InputError("checkpoint '" + path + "': format version " +
                       (version.isInt() ? std::to_string(version.toInt()) : "?") +
                       ", this build reads version " + std::to_string(kCheckpointVersion));
    archive_.read("config", config);
    archive_.read("state", text);
    yaml = config.toStringRef();
    state = text.toStringRef();
    torch::serialize::InputArchive ema;
    has_ema_ = archive_.try_read("ema", ema);
    torch::serialize::InputArchive optimizer;
    has_optimizer_ = archive_.try_read("optimizer", optimizer);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError("checkpoint '" + path +
                     "': cannot be read (truncated or not a checkpoint): " + first_line(e.what()));
  }
  config_ = parse_config(yaml, path + " (its config)");
  try {
    state_ = TrainState::from_json(nlohmann::json::parse(state));
  } catch (const std::exception& e) {
    throw InputError("checkpoint '" + path + "': " + first_line(e.what()));
  }
}

namespace {

// A file can hold readable but non-finite weights (saved from a diverged run, or edited); they
// would train on as NaN loss or reach IK as NaN joints.
void check_finite(const torch::nn::Module& model, const std::string& path) {
  torch::NoGradGuard no_grad;
  for (const auto& named : model.named_parameters())
    if (!torch::isfinite(named.value()).all().item<bool>())
      throw InputError(path + ": weight '" + named.key() +
                       "' holds NaN or Inf (a damaged checkpoint)");
}

}  // namespace

void CheckpointFile::load_model(torch::nn::Module& model, bool ema) {
  const char* part = ema && has_ema_ ? "ema" : "model";
  const auto before = shapes(model);
  try {
    torch::serialize::InputArchive sub;
    archive_.read(part, sub);
    model.load(sub);
  } catch (const std::exception& e) {
    throw InputError("checkpoint '" + path_ + "': its " + part +
                     " weights do not fit the model: " + first_line(e.what()));
  }
  if (shapes(model) != before)
    throw InputError("checkpoint '" + path_ + "': its " + part +
                     " weights have other shapes than the model of its config");
  check_finite(model, path_);
}

namespace {

// load_matching() for one module and its archive, recursively; names are "prefix.name".
void copy_matching(torch::nn::Module& module, torch::serialize::InputArchive& archive,
                   const std::string& prefix, const std::string& path,
                   std::vector<std::string>& missing) {
  const auto copy = [&](const std::string& name, torch::Tensor& into, bool buffer) {
    torch::Tensor read;
    if (!archive.try_read(name, read, buffer)) return missing.push_back(prefix + name);
    if (read.sizes() != into.sizes())
      throw InputError("checkpoint '" + path + "': " + prefix + name + " is " +
                       c10::str(read.sizes()) + " there but " + c10::str(into.sizes()) +
                       " in the model of this config");
    into.copy_(read);
  };
  torch::NoGradGuard no_grad;
  for (auto& p : module.named_parameters(/*recurse=*/false)) copy(p.key(), p.value(), false);
  for (auto& b : module.named_buffers(/*recurse=*/false)) copy(b.key(), b.value(), true);
  for (const auto& child : module.named_children()) {
    torch::serialize::InputArchive sub;
    if (archive.try_read(child.key(), sub)) {
      copy_matching(*child.value(), sub, prefix + child.key() + ".", path, missing);
    } else {
      for (const auto& p : child.value()->named_parameters())
        missing.push_back(prefix + child.key() + "." + p.key());
    }
  }
}

}  // namespace

std::vector<std::string> CheckpointFile::load_matching(torch::nn::Module& model) {
  torch::serialize::InputArchive sub;
  archive_.read(has_ema_ ? "ema" : "model", sub);
  std::vector<std::string> missing;
  copy_matching(model, sub, "", path_, missing);
  check_finite(model, path_);
  return missing;
}

void CheckpointFile::load_optimizer(torch::optim::Optimizer& optimizer) {
  try {
    torch::serialize::InputArchive sub;
    archive_.read("optimizer", sub);
    optimizer.load(sub);
  } catch (const std::exception& e) {
    throw InputError("checkpoint '" + path_ +
                     "': its optimizer state does not fit: " + first_line(e.what()));
  }
  move_optimizer_state(optimizer);
}

void CheckpointFile::restore_rng() {
  torch::Tensor state;
  archive_.read("rng", state);
  auto generator = at::detail::getDefaultCPUGenerator();
  std::lock_guard<std::mutex> lock(generator.mutex());
  generator.set_state(state);
}

std::string checkpoint_dir(const std::string& run_dir) {
  return (fs::path(run_dir) / "checkpoints").string();
}

std::string step_checkpoint_path(const std::string& run_dir, int64_t step) {
  char name[64];
  std::snprintf(name, sizeof name, "step-%08ld.pt", long(step));
  return (fs::path(checkpoint_dir(run_dir)) / name).string();
}

std::string best_checkpoint_path(const std::string& run_dir) {
  return (fs::path(checkpoint_dir(run_dir)) / "best.pt").string();
}

std::vector<std::pair<int64_t, std::string>> list_checkpoints(const std::string& run_dir) {
  std::vector<std::pair<int64_t, std::string>> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(checkpoint_dir(run_dir), ec)) {
    const std::string name = entry.path().filename().string();
    // Exactly "step-<digits>.pt": temporary files ("...pt.tmp123") do not match.
    if (name.size() < 9 || name.rfind("step-", 0) != 0 || name.substr(name.size() - 3) != ".pt")
      continue;
    const std::string digits = name.substr(5, name.size() - 8);
    if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    out.emplace_back(std::stoll(digits), entry.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string latest_checkpoint(const std::string& run_dir) {
  const auto all = list_checkpoints(run_dir);
  return all.empty() ? "" : all.back().second;
}

void prune_checkpoints(const std::string& run_dir, int64_t keep) {
  const auto all = list_checkpoints(run_dir);
  std::error_code ignored;
  for (size_t i = 0; i + size_t(keep) < all.size(); ++i) fs::remove(all[i].second, ignored);
  remove_stale_temporaries(checkpoint_dir(run_dir));
}

LoadedModel load_model(const std::string& checkpoint_or_run_dir, bool ema) {
  std::string path = checkpoint_or_run_dir;
  if (fs::is_directory(path)) {
    path = fs::exists(best_checkpoint_path(path)) ? best_checkpoint_path(path)
                                                  : latest_checkpoint(path);
    if (path.empty())
      throw InputError("run directory '" + checkpoint_or_run_dir + "' has no checkpoint in " +
                       checkpoint_dir(checkpoint_or_run_dir));
  }
  CheckpointFile file(path);
  // The checkpoint holds every weight, a frozen backbone's too: no weights file is read.
  ModelConfig model_config = file.config().model;
  model_config.video.weights.clear();
  model::SkelMoModel model(model_config);
  file.load_model(*model, ema);
  model->eval();
  return {file.config(), model, file.state().step, path};
}

void export_model(const LoadedModel& loaded, const std::string& out) {
  const TrainState state = CheckpointFile(loaded.path).state();
  save_checkpoint(out, {&loaded.config, &state, loaded.model.ptr().get(), nullptr, nullptr});
}

bool fixes_the_model(const std::string& key) {
  static const std::vector<std::string> data_keys = {"data.frames",         "data.image_size",
                                                     "data.views",          "data.view_size",
                                                     "data.vertex_samples", "data.clip_tracks"};
  if (key == "diffusion.cond_dropout" || key == "diffusion.patch_dropout") return false;
  return key.rfind("model.", 0) == 0 || key.rfind("diffusion.", 0) == 0 ||
         std::find(data_keys.begin(), data_keys.end(), key) != data_keys.end();
}

std::string model_config_mismatch(const Config& checkpoint, const Config& config) {
  const auto a = flatten(checkpoint), b = flatten(config);
  for (size_t i = 0; i < a.size() && i < b.size(); ++i)
    if (fixes_the_model(a[i].first) && a[i].second != b[i].second)
      return a[i].first + ": the checkpoint has " + a[i].second + ", the config has " + b[i].second;
  return "";
}

}  // namespace skelmo::train
