#include "skelmo/data/batch.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "skelmo/asset/skeleton.h"
#include "skelmo/core/error.h"
#include "skelmo/fit/tracks.h"

namespace skelmo::data {
namespace {

void recompute_topology(Sample& s) {
  Skeleton skeleton;
  skeleton.names = s.names;
  skeleton.parents = s.parents;
  skeleton.rest_local.assign(s.parents.size(), Transform{});
  const auto hops = hop_distances(skeleton, 255);
  const auto relations = skelmo::relations(skeleton);
  s.hops.assign(hops.begin(), hops.end());
  s.relations.resize(relations.size());
  for (size_t i = 0; i < relations.size(); ++i) s.relations[i] = uint8_t(relations[i]);
}

template <class T>
void erase_column(std::vector<T>& rows, int columns, int width, int column) {
  // rows: [R, columns, width] -> [R, columns - 1, width] without `column`.
  std::vector<T> out;
  out.reserve(rows.size());
  for (size_t r = 0; r < rows.size() / size_t(columns * width); ++r)
    for (int c = 0; c < columns; ++c)
      if (c != column)
        out.insert(out.end(), rows.begin() + (r * columns + c) * width,
                   rows.begin() + (r * columns + c + 1) * width);
  rows.swap(out);
}

// [R, columns, 3] -> [R, columns + 1, 3] with the midpoint of columns a and b inserted at `at`.
void insert_midpoint(std::vector<float>& rows, int columns, int at, int a, int b) {
  std::vector<float> out;
  out.reserve(rows.size() / columns * (columns + 1));
  for (size_t r = 0; r < rows.size() / size_t(columns * 3); ++r) {
    const float* row = rows.data() + r * columns * 3;
    for (int c = 0; c <= columns; ++c) {
      if (c == at)
        for (int k = 0; k < 3; ++k) out.push_back(0.5f * (row[a * 3 + k] + row[b * 3 + k]));
      if (c < columns) out.insert(out.end(), row + c * 3, row + c * 3 + 3);
    }
  }
  rows.swap(out);
}

void remove_leaf(Sample& s, int j) {
  const int J = s.num_joints(), parent = s.parents[size_t(j)];
  s.names.erase(s.names.begin() + j);
  s.parents.erase(s.parents.begin() + j);
  for (int& p : s.parents)
    if (p > j) --p;
  erase_column(s.rest, J, 3, j);
  erase_column(s.positions, J, 3, j);
  erase_column(s.tracks, J, 3, j);
  for (int32_t& k : s.skin_joints) k = k == j ? parent - (parent > j) : k - (k > j);
}

// Resized to size x size.
cv::Mat resized(const cv::Mat& rgb, int size) {
  cv::Mat out = rgb;
  if (rgb.rows != size || rgb.cols != size)
    cv::resize(rgb, out, {size, size}, 0, 0, rgb.rows > size ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

// RGB 8-bit -> [3, H, W] float in [0, 1], with a colour gain and offset per channel.
void write_image(const cv::Mat& rgb, float* out, const float gain[3], const float offset[3]) {
  const int H = rgb.rows, W = rgb.cols;
  for (int y = 0; y < H; ++y) {
    const uint8_t* row = rgb.ptr<uint8_t>(y);
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < 3; ++c)
        out[(size_t(c) * H + y) * W + x] =
            std::clamp(row[x * 3 + c] / 255.0f * gain[c] + offset[c], 0.0f, 1.0f);
  }
}

struct Jitter {
  float gain[3] = {1, 1, 1}, offset[3] = {0, 0, 0};
  static Jitter random(std::mt19937_64& rng) {
    std::uniform_real_distribution<float> brightness(0.8f, 1.2f), tint(0.93f, 1.07f),
        shift(-0.05f, 0.05f);
    Jitter j;
    const float b = brightness(rng), o = shift(rng);
    for (int c = 0; c < 3; ++c) {
      j.gain[c] = b * tint(rng);
      j.offset[c] = o;
    }
    return j;
  }
};

// A clip's frames [F, 3, S, S] tracked from the framed places of rest [J, 3] turned by
// start_heading (radians, Sample::start_heading) in its first frame -> [F, J, 3].
torch::Tensor track_clip(const torch::Tensor& clip, const torch::Tensor& rest,
                         float start_heading) {
  const auto joints = torch::ones({1, rest.size(0)}, torch::kBool);
  const auto first = fit::start_rest(rest.unsqueeze(0), torch::full({1}, start_heading), joints);
  const auto places = fit::joint_grid_place(first, joints, clip.size(2));
  return fit::point_tracks(clip.unsqueeze(0), torch::ones({1, clip.size(0)}, torch::kBool), places,
                           joints)[0];
}

// A sample's stored tracks [L, J, 3] (row, col, held), from its `stored` px frames to `size` px
// (pixel centres map to pixel centres).
torch::Tensor stored_tracks(const Sample& s, int stored, int size) {
  const auto tracks = torch::tensor(s.tracks).view({s.num_frames(), s.num_joints(), 3});  // a copy
  if (stored != size)
    tracks.slice(-1, 0, 2).add_(0.5f).mul_(float(size) / float(stored)).sub_(0.5f);
  return tracks;
}

// Topology augmentation of one training sample (AnyTop), in place: with probability p, drop
// 10-30% of its end joints or insert a joint on a random bone.
void augment_topology(Sample& s, double p, std::mt19937_64& rng) {
  if (!(p > 0 && std::uniform_real_distribution<double>(0, 1)(rng) < p && s.num_joints() > 3))
    return;
  if (std::uniform_int_distribution<int>(0, 1)(rng) == 0) {
    int leaves = 0;
    std::vector<int> children(s.parents.size(), 0);
    for (int parent : s.parents)
      if (parent >= 0) ++children[size_t(parent)];
    for (int j = 1; j < s.num_joints(); ++j) leaves += children[size_t(j)] == 0;
    const double share = std::uniform_real_distribution<double>(0.1, 0.3)(rng);
    drop_end_joints(s, std::max(1, int(share * leaves + 0.5)), rng());
  } else {
    insert_joint(s, std::uniform_int_distribution<int>(1, s.num_joints() - 1)(rng));
  }
}

// The frames of a sample that its batch window shows: [start, start + frames).
struct Window {
  int64_t start = 0, frames = 0;
};

Window window_of(const Sample& s, const BatchOptions& options, std::mt19937_64& rng) {
  const int64_t L = options.frames, Ls = s.num_frames();
  Window w;
  w.start = options.window_start >= 0
                ? std::min<int64_t>(options.window_start, std::max<int64_t>(Ls - 1, 0))
            : options.random_crop && Ls > L ? std::uniform_int_distribution<int64_t>(0, Ls - L)(rng)
                                            : 0;
  w.frames = std::min(L, Ls - w.start);
  return w;
}

// The batch's tensors for `samples` padded to J joints, all zero (no joint, no frame real).
Batch empty_batch(const std::vector<Sample>& samples, const BatchOptions& options, int64_t J) {
  const int64_t B = int64_t(samples.size()), L = options.frames;
  const int64_t N = samples[0].num_views(), V = samples[0].num_vertices();
  const int64_t S = options.image_size, Sv = options.view_size;
  Batch batch;
  ModelInputs& in = batch.inputs;
  in.rest = torch::zeros({B, J, 3});
  in.joint_mask = torch::zeros({B, J}, torch::kBool);
  in.frame_mask = torch::zeros({B, L}, torch::kBool);
  in.hops = torch::zeros({B, J, J}, torch::kLong);
  in.relations = torch::full({B, J, J}, int64_t(Relation::none), torch::kLong);
  in.video = torch::zeros({B, L, 3, S, S});
  in.views = torch::zeros({B, N, 3, Sv, Sv});
  in.projections = torch::zeros({B, N, V, 2});
  in.visibility = torch::zeros({B, N, V}, torch::kBool);
  in.skin = torch::zeros({B, J, V});
  if (options.clip_tracks) in.tracks = torch::zeros({B, L, J, 3});
  in.start_heading = torch::zeros({B});
  const bool any_roots =
      std::any_of(samples.begin(), samples.end(), [](const Sample& s) { return !s.roots.empty(); });
  if (any_roots)  // identity (the rest pose) for a sample without a search
    in.roots = torch::eye(3, 4).expand({B, L, 3, 4}).contiguous();
  batch.motion = torch::zeros({B, L, J, 3});
  return batch;
}

// Sample b's skeleton, the window's motion, its views' vertex projections and its skin.
void write_skeleton(Batch& batch, int64_t b, const Sample& s, const Window& w) {
  ModelInputs& in = batch.inputs;
  const int64_t Js = s.num_joints(), N = in.projections.size(1), V = in.projections.size(2);
  auto rest = in.rest.accessor<float, 3>();
  auto joint_mask = in.joint_mask.accessor<bool, 2>();
  auto frame_mask = in.frame_mask.accessor<bool, 2>();
  auto hops = in.hops.accessor<int64_t, 3>();
  auto relations = in.relations.accessor<int64_t, 3>();
  auto projections = in.projections.accessor<float, 4>();
  auto visibility = in.visibility.accessor<bool, 3>();
  auto skin = in.skin.accessor<float, 3>();
  auto motion = batch.motion.accessor<float, 4>();
  in.start_heading[b] = s.start_heading;
  for (int64_t j = 0; j < Js; ++j) {
    joint_mask[b][j] = true;
    for (int k = 0; k < 3; ++k) rest[b][j][k] = s.rest[size_t(j * 3 + k)];
    for (int64_t i = 0; i < Js; ++i) {
      hops[b][j][i] = s.hops[size_t(j * Js + i)];
      relations[b][j][i] = s.relations[size_t(j * Js + i)];
    }
  }
  for (int64_t l = 0; l < w.frames; ++l) {
    frame_mask[b][l] = true;
    for (int64_t j = 0; j < Js; ++j)
      for (int k = 0; k < 3; ++k)
        motion[b][l][j][k] = s.positions[size_t(((w.start + l) * Js + j) * 3 + k)];
  }
  for (int64_t n = 0; n < N; ++n)
    for (int64_t v = 0; v < V; ++v) {
      const size_t from = size_t(n * V + v);
      projections[b][n][v][0] = s.projections[from * 2];
      projections[b][n][v][1] = s.projections[from * 2 + 1];
      visibility[b][n][v] = s.visible[from] != 0;
    }
  for (int64_t v = 0; v < V; ++v)
    for (int k = 0; k < s.influences; ++k) {
      const int32_t j = s.skin_joints[size_t(v * s.influences + k)];
      if (j >= 0) skin[b][j][v] += s.skin_weights[size_t(v * s.influences + k)];
    }
}

// Sample b's video frames of the window and, with clip tracks, their rows of the tracks of the
// whole clip from its first frame: the sample's stored ones, or else those of every frame up to
// the window's end, decoded and tracked here.
void write_video(Batch& batch, int64_t b, const Sample& s, const Window& w,
                 const BatchOptions& options, const Jitter& jitter) {
  ModelInputs& in = batch.inputs;
  const int64_t S = options.image_size, Js = s.num_joints();
  const bool track_here = options.clip_tracks && s.tracks.empty();
  const int64_t decoded = track_here ? w.start + w.frames : w.frames;
  auto clip = track_here ? torch::zeros({decoded, 3, S, S}) : in.video[b];
  float* pixels = clip.data_ptr<float>();
  int stored_side = 0;  // the stored frames' side, which stored tracks are in
  for (int64_t l = 0; l < decoded; ++l) {
    const cv::Mat frame = decode_image(s.video[size_t(track_here ? l : w.start + l)], s.info.id);
    stored_side = frame.rows;
    write_image(resized(frame, int(S)), pixels + l * 3 * S * S, jitter.gain, jitter.offset);
  }
  if (!options.clip_tracks) return;
  const auto window = torch::arange(w.start, w.start + w.frames, torch::kLong);
  if (track_here) in.video[b].slice(0, 0, w.frames).copy_(clip.index_select(0, window));
  const auto tracks = track_here ? track_clip(clip, in.rest[b].slice(0, 0, Js), s.start_heading)
                                 : stored_tracks(s, stored_side, int(S));
  in.tracks[b].slice(0, 0, w.frames).slice(1, 0, Js).copy_(tracks.index_select(0, window));
}

// Sample b's searched roots [L, 3, 4] of the window (data::Sample::roots).
void write_roots(Batch& batch, int64_t b, const Sample& s, const Window& w) {
  if (s.roots.empty()) return;
  if (int64_t(s.roots.size()) != s.num_frames() * 12)
    throw InputError(s.info.id + ": " + std::to_string(s.roots.size() / 12) +
                     " searched roots for " + std::to_string(s.num_frames()) + " frames");
  auto roots = batch.inputs.roots.accessor<float, 4>();
  for (int64_t l = 0; l < w.frames; ++l)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c)
        roots[b][l][r][c] = s.roots[size_t((w.start + l) * 12 + r * 4 + c)];
}

// With probability p the start heading h the model is told (and its tracks start from) becomes
// one a silhouette cannot tell from it: mirrored (-h) or the back taken for the front (180 - h).
void mistake_heading(Sample& s, double p, std::mt19937_64& rng) {
  if (p <= 0.0 || std::uniform_real_distribution<double>(0.0, 1.0)(rng) >= p) return;
  const float h = s.start_heading;
  s.start_heading = std::bernoulli_distribution(0.5)(rng)
                        ? -h
                        : float(std::remainder(M_PI - double(h), 2.0 * M_PI));
}

}  // namespace

BatchOptions BatchOptions::from(const DataConfig& data) {
  BatchOptions options;
  options.frames = int(data.frames);
  options.image_size = int(data.image_size);
  options.view_size = int(data.view_size);
  options.clip_tracks = data.clip_tracks;
  return options;
}

BatchOptions BatchOptions::training(const DataConfig& data) {
  BatchOptions options = from(data);
  options.random_crop = true;
  options.topology_augment = data.topology_augment;
  options.image_augment = true;
  options.heading_error = data.heading_error;
  return options;
}

torch::Tensor video_tracks(const Sample& sample, int image_size) {
  const int64_t F = sample.num_frames(), J = sample.num_joints(), S = image_size;
  auto clip = torch::zeros({F, 3, S, S});
  const Jitter none;
  for (int64_t l = 0; l < F; ++l)
    write_image(resized(decode_image(sample.video[size_t(l)], sample.info.id), int(S)),
                clip.data_ptr<float>() + l * 3 * S * S, none.gain, none.offset);
  return track_clip(clip, torch::tensor(sample.rest).view({J, 3}), sample.start_heading);
}

void drop_end_joints(Sample& s, int count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (int n = 0; n < count && s.num_joints() > 2; ++n) {
    std::vector<int> leaves;
    std::vector<int> children(s.parents.size(), 0);
    for (int p : s.parents)
      if (p >= 0) ++children[size_t(p)];
    for (int j = 1; j < s.num_joints(); ++j)
      if (children[size_t(j)] == 0) leaves.push_back(j);
    if (leaves.empty()) break;
    remove_leaf(s, leaves[std::uniform_int_distribution<size_t>(0, leaves.size() - 1)(rng)]);
  }
  s.rotations.clear();
  s.root_translations.clear();
  recompute_topology(s);
  s.info.joints = s.num_joints();
}

void insert_joint(Sample& s, int child) {
  const int J = s.num_joints(), parent = s.parents[size_t(child)];
  if (parent < 0) throw Error("insert_joint: joint " + std::to_string(child) + " is a root");
  insert_midpoint(s.rest, J, child, parent, child);
  insert_midpoint(s.positions, J, child, parent, child);
  insert_midpoint(s.tracks, J, child, parent, child);
  for (int& p : s.parents)
    if (p >= child) ++p;
  s.parents.insert(s.parents.begin() + child, parent);
  s.parents[size_t(child) + 1] = child;
  s.names.insert(s.names.begin() + child, s.names[size_t(child)] + "_in");
  for (int32_t& k : s.skin_joints)
    if (k >= child) ++k;
  s.rotations.clear();
  s.root_translations.clear();
  recompute_topology(s);
  s.info.joints = s.num_joints();
}

Batch collate(std::vector<Sample> samples, const BatchOptions& options,
              const std::vector<uint64_t>& seeds) {
  if (samples.empty()) throw Error("collate: no samples");
  if (seeds.size() != samples.size()) throw Error("collate: one seed per sample");
  const int64_t B = int64_t(samples.size());
  const int64_t N = samples[0].num_views(), V = samples[0].num_vertices();
  std::vector<std::mt19937_64> rngs;
  for (uint64_t seed : seeds) rngs.emplace_back(seed);

  int64_t J = 0;
  for (int64_t b = 0; b < B; ++b) {
    Sample& s = samples[size_t(b)];
    mistake_heading(s, options.heading_error, rngs[size_t(b)]);
    if (s.num_views() != N || s.num_vertices() != V)
      throw InputError(s.info.id + ": " + std::to_string(s.num_views()) + " views and " +
                       std::to_string(s.num_vertices()) + " vertices, the batch has " +
                       std::to_string(N) + " and " + std::to_string(V));
    augment_topology(s, options.topology_augment, rngs[size_t(b)]);
    J = std::max<int64_t>(J, s.num_joints());
  }

  Batch batch = empty_batch(samples, options, J);
  const int64_t Sv = options.view_size;
  for (int64_t b = 0; b < B; ++b) {
    const Sample& s = samples[size_t(b)];
    std::mt19937_64& rng = rngs[size_t(b)];
    const int64_t Js = s.num_joints(), Ls = s.num_frames();
    if (int64_t(s.positions.size()) != Ls * Js * 3)
      throw InputError(s.info.id + ": " + std::to_string(s.positions.size() / 3) +
                       " joint positions for " + std::to_string(Ls) + " frames of " +
                       std::to_string(Js) + " joints");
    const Window w = window_of(s, options, rng);
    write_skeleton(batch, b, s, w);
    const Jitter video_jitter = options.image_augment ? Jitter::random(rng) : Jitter{};
    const Jitter view_jitter = options.image_augment ? Jitter::random(rng) : Jitter{};
    write_video(batch, b, s, w, options, video_jitter);
    write_roots(batch, b, s, w);
    float* views = batch.inputs.views[b].data_ptr<float>();
    for (int64_t n = 0; n < N; ++n)
      write_image(resized(decode_image(s.views[size_t(n)], s.info.id), int(Sv)),
                  views + n * 3 * Sv * Sv, view_jitter.gain, view_jitter.offset);
    batch.infos.push_back(s.info);
  }
  return batch;
}

}  // namespace skelmo::data
