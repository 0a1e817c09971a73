#pragma once
// The run.limits the readers of this process check (asset files, glTF JSON, clips, images,
// rendered videos). Process-wide, like the thread count: start_program sets them from the config
// before any work starts; until then (the fuzz targets, most tests) they are the defaults.
#include "skelmo/core/config.h"

namespace skelmo {

const LimitsConfig& limits();
void set_limits(const LimitsConfig& limits);

}  // namespace skelmo
