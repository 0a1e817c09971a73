#pragma once
// `skelmo dataset stats`: what a dataset holds (the paper's Fig. 2): counts per category, motion
// and split as a Markdown table, joint-count and frame-count histograms as PNG plots, and a
// contact sheet of sample characters (a static view) and of driving-video frames. torch-free.
#include <string>

#include "skelmo/data/dataset.h"

namespace skelmo::data {

struct StatsFiles {
  std::string markdown, joints_png, frames_png, sheet_png, videos_png;
};

// Writes REPORT_DIR/joints.png, frames.png, characters.png and videos.png (five frames of one
// sample per category), then stats.md linking them, each atomically.
StatsFiles write_stats(const Dataset& dataset, const std::string& report_dir,
                       int characters_per_category = 4);

}  // namespace skelmo::data
