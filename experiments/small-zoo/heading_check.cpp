// How well model.heading's fit (skelmo::model::track_heading over data.clip_tracks point tracks)
// reads the truth's heading, per group and motion, and what the rest pose turned by it scores.
// The truth's heading per frame: the yaw about +Y that best takes the rest pose to the frame's
// joints (least squares in the ground plane, both centred). Whole clips, one window of all
// their frames. Not part of the build; against a built tree (session 13):
//   c++ -O2 -std=c++17 -I. -isystem /usr/include/torch/csrc/api/include \
//     -isystem /usr/include/eigen3 -isystem /usr/include/opencv4 -D_GLIBCXX_USE_CXX11_ABI=1 \
//     -DSPDLOG_COMPILED_LIB -DSPDLOG_FMT_EXTERNAL -DSPDLOG_SHARED_LIB -DFMT_SHARED \
//     -c experiments/small-zoo/heading_check.cpp -o /tmp/heading_check.o
//   c++ /tmp/heading_check.o -o /tmp/heading_check $(grep -A3 'build skelmo:' build/build.ninja |
//     grep LINK_LIBRARIES | sed 's/.*LINK_LIBRARIES = //; s/"//g;
//     s|libskelmo.a|build/libskelmo.a|')
//   /tmp/heading_check datasets/zoo-30k 60   (60 val insects and 60 training samples)
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "skelmo/data/batch.h"
#include "skelmo/data/dataset.h"
#include "skelmo/model/tracks.h"
#include "skelmo/model/video.h"

using namespace skelmo;

int main(int argc, char** argv) {
  if (argc < 3) return std::fprintf(stderr, "usage: heading_check DATASET SAMPLES\n"), 2;
  const auto dataset = data::Dataset::open(argv[1]);
  const int limit = std::atoi(argv[2]);
  // per group and motion: |truth|, |fit - truth|, rest, turned by fit, turned by truth, frames
  std::map<std::string, std::array<double, 6>> sums;
  for (auto split : {Split::val, Split::train}) {
    int taken = 0;
    for (auto i : dataset->indices(split)) {
      const auto& info = dataset->samples()[size_t(i)];
      const bool insect = split == Split::val && info.split_reason == "unseen_family";
      if (split == Split::val && !insect) continue;
      if (++taken > limit) break;
      const data::Sample sample = dataset->read(i);
      data::BatchOptions options;
      options.frames = sample.num_frames();
      options.image_size = 128;
      options.view_size = 64;
      options.clip_tracks = true;
      options.window_start = 0;
      const auto batch = data::collate({sample}, options, {1});
      const auto& in = batch.inputs;
      const auto start = model::joint_grid_place(in.rest, in.joint_mask, 128);
      const auto fit = model::track_heading(in.tracks, start, in.rest, in.joint_mask)[0];  // [L]
      const auto rest = in.rest[0], truth = batch.motion[0];  // [J, 3], [L, J, 3]
      auto& s = sums[std::string(insect ? "insects " : "train ") + info.motion];
      for (int64_t l = 0; l < truth.size(0); ++l) {
        const auto p = truth[l] - truth[l].mean(0), r = rest - rest.mean(0);
        const double c = (p.select(1, 0) * r.select(1, 0) + p.select(1, 2) * r.select(1, 2))
                             .sum()
                             .item<double>();
        const double n = (p.select(1, 0) * r.select(1, 2) - p.select(1, 2) * r.select(1, 0))
                             .sum()
                             .item<double>();
        const double heading = std::atan2(n, c);
        double miss = std::abs(fit[l].item<double>() - heading);
        if (miss > M_PI) miss = 2 * M_PI - miss;
        const auto turned = [&](const torch::Tensor& h) {  // h [1, 1]
          return rest + model::turned_rest_offsets(in.rest, h, in.joint_mask)[0][0];
        };
        const auto error = [&](const torch::Tensor& pose) {
          return (truth[l] - pose).norm(2, -1).mean().item<double>();
        };
        s[0] += std::abs(heading);
        s[1] += miss;
        s[2] += error(rest);
        s[3] += error(turned(fit.slice(0, l, l + 1).unsqueeze(0)));
        s[4] += error(turned(torch::full({1, 1}, heading)));
        s[5] += 1;
      }
    }
  }
  std::printf(
      "| group, motion | truth's heading (mean abs, rad) | fit's miss | rest pose | rest turned "
      "by the fit | by the truth's heading |\n|---|---:|---:|---:|---:|---:|\n");
  for (const auto& [key, s] : sums)
    std::printf("| %s | %.3f | %.3f | %.4f | %.4f | %.4f |\n", key.c_str(), s[0] / s[5],
                s[1] / s[5], s[2] / s[5], s[3] / s[5], s[4] / s[5]);
}
