#include "skelmo/sample/settings.h"

#include <filesystem>
#include <sstream>

#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/train/checkpoint.h"

namespace skelmo::sample {
namespace {

std::string number_text(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

}  // namespace

std::vector<std::string> SampleFlags::overrides() const {
  std::vector<std::string> out;
  if (steps) out.push_back("sample.steps=" + std::to_string(*steps));
  if (seed) out.push_back("run.seed=" + std::to_string(*seed));
  if (samples) out.push_back("sample.samples=" + std::to_string(*samples));
  if (guidance) out.push_back("sample.guidance=" + number_text(*guidance));
  return out;
}

ResolvedConfig resolve_sample_config(const Config& checkpoint, const std::string& checkpoint_path,
                                     const std::vector<std::string>& files,
                                     const std::vector<std::string>& overrides,
                                     const SampleFlags& flags) {
  std::vector<std::string> all = overrides;
  for (const auto& text : flags.overrides()) all.push_back(text);
  const std::string base = checkpoint_path + " (its config)";
  if (files.empty() && all.empty()) return {checkpoint, {base}, {}};

  // The config layer reads files, so the checkpoint's config becomes the first file.
  const ScratchDir scratch("sample");  // the checkpoint's config as a layer file
  const std::string layer = scratch.file("checkpoint-config.yaml");
  write_file_atomic(layer, dump_config(checkpoint, {"config of " + checkpoint_path}));
  std::vector<std::string> layers = {layer};
  layers.insert(layers.end(), files.begin(), files.end());
  ResolvedConfig resolved = load_config(layers, all);
  for (auto& f : resolved.files)
    if (f == layer) f = base;

  const std::string mismatch = train::model_config_mismatch(checkpoint, resolved.config);
  if (!mismatch.empty())
    throw InputError(mismatch +
                     " (the model is fixed by its checkpoint; a sampling config may change "
                     "sample.*, run.* and keys the model does not depend on)");
  return resolved;
}

}  // namespace skelmo::sample
