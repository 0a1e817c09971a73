#include "skelmo/sample/animate.h"

#include <optional>

#include "skelmo/core/stopwatch.h"
#include "skelmo/fit/video_search.h"
#include "skelmo/sample/subject_framing.h"

namespace skelmo::sample {

namespace {

// `p` [F, J, 3] moved per frame as the root moved from `from` to `to` (motions of one skeleton
// whose roots alone differ): every joint takes the root's rigid move.
void move_with_root(JointPositions& p, const Skeleton& skeleton, const Motion& from,
                    const Motion& to) {
  for (int l = 0; l < p.frames; ++l) {
    const Eigen::Matrix4f move =
        local_transform(skeleton, to, l, 0) * local_transform(skeleton, from, l, 0).inverse();
    for (int j = 0; j < p.joints; ++j) p.at(l, j) = (move * p.at(l, j).homogeneous()).head<3>();
  }
}

// A subject framed more widely than the protocol's reads better brought to its scale (the model
// alone on the real test characters at framing 4: 1.26x the rest pose's MPJPE as it is, 0.94x
// zoomed; experiments/framing): a.generated again from `frames` zoomed to `framing`, facing as
// output 0 was chosen to, the time of both passes kept.
void generate_nearer(Animation& a, model::SkelMoModelImpl& model,
                     const diffusion::GaussianDiffusion& diffusion, const Asset& asset,
                     data::Sample rest, const std::vector<cv::Mat>& frames, float framing,
                     const GenerateOptions& options, c10::Device device) {
  rest.start_heading = a.start_heading;
  const std::vector<cv::Mat> near_frames =
      zoomed(frames, framing, rest_frame(asset.mesh, asset.skeleton));
  Generated near = generate(model, diffusion, rest, near_frames, options, device);
  near.condition_seconds += a.generated.condition_seconds;
  near.sampling_seconds += a.generated.sampling_seconds;
  a.generated = std::move(near);
}

}  // namespace

Animation animate(model::SkelMoModelImpl& model, const diffusion::GaussianDiffusion& diffusion,
                  const Asset& asset, const data::Sample& rest, const std::vector<cv::Mat>& frames,
                  GenerateOptions options, const Config& config, c10::Device device) {
  const bool searched_tracks = config.sample.searched_tracks && !options.given_tracks.defined();
  const bool candidate = config.sample.choose_by_silhouette;
  const bool origin = config.model.representation == Representation::search_offset;
  const bool start_heading = config.sample.start_heading == StartHeading::search;
  Animation a;
  auto start = Clock::now();
  std::optional<fit::RootSearch> search;
  if (searched_tracks || candidate || origin || start_heading)
    search = fit::search_video(asset, rest.rest, frames, config);
  data::Sample first = rest;  // the rest as the model takes it to stand in frame 0
  a.searched = search.has_value();
  if (search) {
    if (searched_tracks)
      options.given_tracks = fit::searched_tracks(*search, asset, rest.rest, config);
    if (origin) options.given_roots = fit::searched_roots(*search, asset);
    if (start_heading) first.start_heading = root_heading(asset.skeleton, search->motion, 0);
  }
  a.search_seconds = seconds_since(start);

  a.start_heading = first.start_heading;
  a.generated = generate(model, diffusion, first, frames, options, device);
  ik::IkOptions ik;
  ik.iterations = int(config.sample.ik_iterations);
  ik.tolerance = float(config.sample.ik_tolerance);
  const auto solve = [&](const Generated& generated) {
    const auto t0 = Clock::now();
    std::vector<ik::IkResult> solved;
    for (const JointPositions& p : generated.positions)
      solved.push_back(ik::solve(asset.skeleton, p, float(config.data.fps), ik));
    a.ik_seconds += seconds_since(t0);
    return solved;
  };
  a.solved = solve(a.generated);
  a.sources.assign(a.solved.size(), "model");
  // The search's frame-0 heading can be far off (a side view mirrored, the back taken for the
  // front), and a model trained on true headings believes it: the motion generated facing the
  // camera competes, per output, by how well it explains the silhouette (ties to the camera).
  if (search && first.start_heading != 0) {
    const Generated facing = generate(model, diffusion, rest, frames, options, device);
    a.generated.sampling_seconds += facing.sampling_seconds;
    const std::vector<ik::IkResult> facing_solved = solve(facing);
    for (size_t k = 0; k < a.solved.size(); ++k) {
      const std::vector<double> c = fit::video_costs(
          search->cameras, asset, frames, {a.solved[k].motion, facing_solved[k].motion}, config);
      if (c[1] > c[0]) continue;
      a.solved[k] = facing_solved[k];
      a.generated.positions[k] = facing.positions[k];
      if (k == 0) a.start_heading = 0;
    }
  }
  if (!candidate || !search) return a;

  // The candidates' searches see the video through the framing that explains it best with output
  // 0's motion (fit::search_framing); the rest pose's search is redone through it where it is
  // not the protocol's.
  start = Clock::now();
  const fit::FramedCameras framed =
      fit::search_framing(search->cameras, asset, frames, a.solved[0].motion, config);
  const std::vector<render::Camera>& cameras = framed.cameras;
  a.framing = framed.framing;
  a.search_seconds += seconds_since(start);
  if (framed.framing > 1.0f) {  // the model reads the subject at its scale (generate_nearer)
    generate_nearer(a, model, diffusion, asset, first, frames, framed.framing, options, device);
    a.solved = solve(a.generated);
  }
  start = Clock::now();
  ik::IkResult rigid;
  rigid.motion = search->motion;
  if (framed.framing != 1.0f)
    if (const auto again = fit::search_video(asset, rest.rest, frames, config, &cameras[0]))
      rigid.motion = again->motion;
  rigid.positions = joint_positions(asset.skeleton, rigid.motion);
  for (size_t k = 0; k < a.solved.size(); ++k) {
    ik::IkResult searched = a.solved[k];
    searched.motion = fit::search_start_root(cameras, asset, frames, a.solved[k].motion, config);
    searched.positions = joint_positions(asset.skeleton, searched.motion);
    const std::vector<double> c = fit::video_costs(
        cameras, asset, frames, {a.solved[k].motion, searched.motion, rigid.motion}, config);
    a.costs.push_back({c[0], c[1], c[2]});
    a.candidates.push_back({a.solved[k].motion, searched.motion, rigid.motion});
    // Articulation first: the rest pose turned and moved must explain the video clearly better
    // than the model's pose does (a rigid body fits any outline a little by turning).
    if (c[2] < config.sample.rigid_advantage * std::min(c[0], c[1])) {
      a.solved[k] = rigid;
      a.generated.positions[k] = rigid.positions;
      a.sources[k] = "root search";
    } else if (c[1] < c[0]) {  // ties go to the model
      move_with_root(a.generated.positions[k], asset.skeleton, a.solved[k].motion, searched.motion);
      a.solved[k] = std::move(searched);
      a.sources[k] = "model searched";
    }
  }
  a.search_seconds += seconds_since(start);
  return a;
}

}  // namespace skelmo::sample
