#pragma once
// The sampler's config: the checkpoint's config is the base (it defines the model and the data
// sizes it was trained at: data.frames = window L, image_size, views, view_size, vertex_samples,
// fps), then the user's -c files and --set overrides, then the flags (--steps, --seed, --samples,
// --guidance, applied as --set sample.steps=... and so on, so the same rules check them).
// A layer may change sample.*, run.* and what the model does not depend on; a key that
// train::model_config_mismatch reports is refused, naming the key.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "skelmo/core/config_io.h"

namespace skelmo::sample {

// The command line's overrides of sample.* and run.seed (unset: the config's).
struct SampleFlags {
  std::optional<int64_t> steps, seed, samples;
  std::optional<double> guidance;
  std::vector<std::string> overrides() const;  // as `key=value` texts
};

// The checkpoint's config with `files`, `overrides` and `flags` layered over it, checked.
// Throws ConfigError naming the file or --set and the key, or InputError naming the key that
// the model depends on when a layer changes it.
ResolvedConfig resolve_sample_config(const Config& checkpoint, const std::string& checkpoint_path,
                                     const std::vector<std::string>& files,
                                     const std::vector<std::string>& overrides,
                                     const SampleFlags& flags);

}  // namespace skelmo::sample
