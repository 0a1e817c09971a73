#include "skelmo/train/source.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <random>
#include <set>

#include "skelmo/core/error.h"
#include "skelmo/train/distributed.h"
#include "skelmo/train/draws.h"

namespace skelmo::train {
namespace {

using torch::indexing::Slice;

}  // namespace

data::ModelInputs map_inputs(const data::ModelInputs& in,
                             const std::function<torch::Tensor(const torch::Tensor&)>& f) {
  const auto g = [&](const torch::Tensor& x) { return x.defined() ? f(x) : x; };
  data::ModelInputs out;
  out.rest = g(in.rest);
  out.joint_mask = g(in.joint_mask);
  out.frame_mask = g(in.frame_mask);
  out.hops = g(in.hops);
  out.relations = g(in.relations);
  out.video = g(in.video);
  out.views = g(in.views);
  out.projections = g(in.projections);
  out.visibility = g(in.visibility);
  out.skin = g(in.skin);
  out.video_features = g(in.video_features);
  out.view_features = g(in.view_features);
  out.tracks = g(in.tracks);
  out.roots = g(in.roots);
  out.start_heading = g(in.start_heading);
  return out;
}

data::Batch slice_batch(const data::Batch& batch, int64_t begin, int64_t end) {
  data::Batch out;
  out.inputs =
      map_inputs(batch.inputs, [&](const torch::Tensor& x) { return x.slice(0, begin, end); });
  out.motion = batch.motion.slice(0, begin, end);
  out.infos.assign(batch.infos.begin() + begin, batch.infos.begin() + end);
  return out;
}

namespace {

class LoaderSource : public BatchSource {
 public:
  LoaderSource(std::shared_ptr<const data::Dataset> dataset, const data::LoaderOptions& options)
      : loader_(std::move(dataset), options) {}
  data::Batch next() override { return loader_.next(); }
  nlohmann::json state() const override {
    const auto s = loader_.state();
    return {{"kind", "loader"}, {"epoch", s.epoch}, {"batch", s.batch}};
  }
  void restore(const nlohmann::json& state) override {
    if (state.value("kind", "") != "loader")
      throw InputError("checkpoint: data state " + state.dump() + " is not a dataset loader's");
    loader_.restore({state.at("epoch").get<int64_t>(), state.at("batch").get<int64_t>()});
  }
  int64_t batches_per_epoch() const override { return loader_.batches_per_epoch(); }

 private:
  data::Loader loader_;
};

class SyntheticSource : public BatchSource {
 public:
  explicit SyntheticSource(const SyntheticOptions& options) : options_(options) {}
  data::Batch next() override { return synthetic_batch(options_, index_++); }
  nlohmann::json state() const override { return {{"kind", "synthetic"}, {"batch", index_}}; }
  void restore(const nlohmann::json& state) override {
    if (state.value("kind", "") != "synthetic")
      throw InputError("checkpoint: data state " + state.dump() + " is not a synthetic source's");
    index_ = state.at("batch").get<int64_t>();
  }
  int64_t batches_per_epoch() const override { return 1000000; }

 private:
  SyntheticOptions options_;
  int64_t index_ = 0;
};

// The whole synthetic batch `index` of stream `seed`, ragged as documented, all ranks alike.
data::Batch whole_synthetic_batch(const SyntheticOptions& options, uint64_t seed, int64_t index,
                                  const std::string& name) {
  auto generator = at::detail::getDefaultCPUGenerator();
  const auto saved = generator.get_state();
  torch::manual_seed(mix_seed(seed, uint64_t(index)));
  const auto synthetic = model::synthetic_batch(options.sizes);
  generator.set_state(saved);

  data::Batch batch;
  batch.inputs = synthetic.inputs;
  batch.motion = synthetic.motion;
  auto& in = batch.inputs;
  const int64_t B = options.sizes.batch, L = options.sizes.frames, J = options.sizes.joints;
  for (int64_t b = 0; b < B; ++b) {
    data::SampleInfo info;
    info.id = name + "-" + std::to_string(index) + "-" + std::to_string(b);
    info.category = "synthetic";
    info.split_reason = b % 2 == 0 ? "seen" : "unseen_family";
    info.frames = int(L);
    info.joints = int(J);
    if (options.ragged) {
      const int64_t real = std::max<int64_t>(1, L - b % 3);
      info.frames = int(real);
      in.frame_mask.index_put_({b, Slice(real)}, false);
      batch.motion.index_put_({b, Slice(real)}, 0.0);
      in.video.index_put_({b, Slice(real)}, 0.0);
      if (b % 2 == 1 && J > 1) {  // the last joint is a leaf: parents come first
        info.joints = int(J - 1);
        in.joint_mask.index_put_({b, J - 1}, false);
        batch.motion.index_put_({b, Slice(), J - 1}, 0.0);
        in.rest.index_put_({b, J - 1}, 0.0);
        in.skin.index_put_({b, J - 1}, 0.0);
      }
    }
    batch.infos.push_back(info);
  }
  return batch;
}

std::vector<std::string> unique_reasons(const std::vector<data::SampleInfo>& infos) {
  std::set<std::string> reasons;
  for (const auto& info : infos) reasons.insert(info.split_reason);
  return {reasons.begin(), reasons.end()};
}

}  // namespace

std::unique_ptr<BatchSource> loader_source(std::shared_ptr<const data::Dataset> dataset,
                                           const data::LoaderOptions& options) {
  return std::make_unique<LoaderSource>(std::move(dataset), options);
}

data::LoaderOptions train_loader_options(const Config& config, int rank, int world_size) {
  data::LoaderOptions options;
  options.split = Split::train;
  options.batch_size = config.train.batch_size;
  options.batch = data::BatchOptions::training(config.data);
  options.shuffle = true;
  options.workers = int(config.data.workers);
  options.seed = uint64_t(config.run.seed);
  options.rank = rank;
  options.world_size = world_size;
  return options;
}

data::Batch synthetic_batch(const SyntheticOptions& options, int64_t index) {
  const auto whole = whole_synthetic_batch(options, options.seed, index, "synthetic");
  const auto [begin, end] = rank_slice(options.sizes.batch, options.rank, options.world_size);
  return slice_batch(whole, begin, end);
}

std::unique_ptr<BatchSource> synthetic_source(const SyntheticOptions& options) {
  return std::make_unique<SyntheticSource>(options);
}

ValidationSet validation_set(const data::Dataset& dataset, const Config& config, int rank,
                             int world_size) {
  auto indices = dataset.indices(Split::val);
  if (indices.empty())
    throw InputError("data.root: dataset '" + dataset.dir() +
                     "' has no val split, which training validates on (rebuild it with "
                     "data.val_families or data.val_fraction set)");
  std::mt19937_64 rng(mix_seed(uint64_t(config.run.seed), hash_text("validation")));
  std::shuffle(indices.begin(), indices.end(), rng);
  indices.resize(std::min<size_t>(indices.size(), size_t(config.train.val_samples)));
  std::sort(indices.begin(), indices.end());
  const auto n = int64_t(indices.size());

  ValidationSet set;
  set.total = n;
  std::vector<data::SampleInfo> infos;
  for (auto i : indices) infos.push_back(dataset.samples()[size_t(i)]);
  set.reasons = unique_reasons(infos);
  const auto [begin, end] = rank_slice(n, rank, world_size);
  std::vector<int64_t> mine, partners;
  for (int64_t p = begin; p < end; ++p) {
    mine.push_back(indices[size_t(p)]);
    partners.push_back(indices[size_t((p + 1) % n)]);
  }
  if (mine.empty()) return set;
  // Each sample's window starts at a place drawn once from its index, not at its first frame:
  // the subset then covers whole clips (a gait passes the origin mid-clip, a turn ends far from
  // the rest pose). A partner's video is its own window, as when it is validated itself.
  auto options = data::BatchOptions::from(config.data);
  options.random_crop = true;
  const uint64_t window_seed = mix_seed(uint64_t(config.run.seed), hash_text("validation window"));
  const auto seeds = [&](const std::vector<int64_t>& samples) {
    std::vector<uint64_t> out;
    for (auto i : samples) out.push_back(mix_seed(window_seed, uint64_t(i)));
    return out;
  };
  set.batch = data::load_batch(dataset, mine, options, seeds(mine));
  const auto partner = data::load_batch(dataset, partners, options, seeds(partners));
  set.swapped_video = partner.inputs.video;
  set.swapped_video_features = partner.inputs.video_features;
  set.swapped_roots = partner.inputs.roots;
  set.swapped_start_heading = partner.inputs.start_heading;
  return set;
}

ValidationSet synthetic_validation_set(const SyntheticOptions& options) {
  const int64_t n = options.sizes.batch;
  const auto whole =
      whole_synthetic_batch(options, mix_seed(options.seed, hash_text("validation")), 0, "val");
  ValidationSet set;
  set.total = n;
  set.reasons = unique_reasons(whole.infos);
  const auto [begin, end] = rank_slice(n, options.rank, options.world_size);
  if (begin == end) return set;
  set.batch = slice_batch(whole, begin, end);
  const auto partners = torch::roll(whole.inputs.video, -1, 0);  // sample p gets p + 1's video
  set.swapped_video = partners.slice(0, begin, end);
  return set;
}

}  // namespace skelmo::train
