#include "skelmo/sample/animate.h"

#include <optional>

#include "skelmo/core/stopwatch.h"
#include "skelmo/fit/video_search.h"

namespace skelmo::sample {

Animation animate(model::SkelMoModelImpl& model, const diffusion::GaussianDiffusion& diffusion,
                  const Asset& asset, const data::Sample& rest, const std::vector<cv::Mat>& frames,
                  GenerateOptions options, const Config& config, c10::Device device) {
  const bool searched_tracks = config.sample.searched_tracks && !options.given_tracks.defined();
  const bool candidate = config.sample.choose_by_silhouette;
  const bool origin = config.model.representation == Representation::search_offset;
  Animation a;
  std::optional<fit::RootSearch> search;
  if (searched_tracks || candidate || origin)
    search = fit::search_video(asset, rest.rest, frames, config);
  a.searched = search.has_value();
  if (search) {
    a.search_seconds = search->seconds;
    if (searched_tracks)
      options.given_tracks = fit::searched_tracks(*search, asset, rest.rest, config);
    if (origin) options.given_roots = fit::searched_roots(*search, asset);
  }

  a.generated = generate(model, diffusion, rest, frames, options, device);
  auto start = Clock::now();
  ik::IkOptions ik;
  ik.iterations = int(config.sample.ik_iterations);
  ik.tolerance = float(config.sample.ik_tolerance);
  for (const JointPositions& p : a.generated.positions) {
    a.solved.push_back(ik::solve(asset.skeleton, p, float(config.data.fps), ik));
    a.sources.push_back("model");
  }
  a.ik_seconds = seconds_since(start);
  if (!candidate || !search) return a;

  start = Clock::now();
  ik::IkResult searched;
  searched.motion = search->motion;
  searched.positions = joint_positions(asset.skeleton, search->motion);
  for (size_t k = 0; k < a.solved.size(); ++k) {
    ik::IkResult slid = a.solved[k];
    slid.motion = fit::slide_to_silhouette(*search, asset, frames, a.solved[k].motion, config);
    slid.positions = joint_positions(asset.skeleton, slid.motion);
    const std::vector<double> c = fit::video_costs(
        *search, asset, frames, {a.solved[k].motion, slid.motion, search->motion}, config);
    a.costs.push_back({c[0], c[1], c[2]});
    if (c[2] < c[0] && c[2] < c[1]) {  // ties go to the model
      a.solved[k] = searched;
      a.generated.positions[k] = searched.positions;
      a.sources[k] = "root search";
    } else if (c[1] < c[0]) {
      // The positions before IK moved with the root: the slide is one offset per frame.
      JointPositions& p = a.generated.positions[k];
      for (int l = 0; l < p.frames; ++l) {
        const Eigen::Vector3f offset = slid.motion.root_translations[size_t(l)] -
                                       a.solved[k].motion.root_translations[size_t(l)];
        for (int j = 0; j < p.joints; ++j) p.at(l, j) += offset;
      }
      a.solved[k] = slid;
      a.sources[k] = "model slid";
    }
  }
  a.search_seconds += seconds_since(start);
  return a;
}

}  // namespace skelmo::sample
