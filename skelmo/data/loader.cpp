#include "skelmo/data/loader.h"

#include <algorithm>
#include <condition_variable>
#include <map>
#include <mutex>
#include <random>
#include <thread>

#include "skelmo/core/error.h"
#include "skelmo/zoo/random.h"

namespace skelmo::data {
namespace {

using zoo::mix_seed;

// Batches are this many times the batch size, sorted by joint count before they are cut, so a
// batch holds similar skeletons (less padding) while epochs still mix every size.
constexpr int64_t kBucketBatches = 8;

}  // namespace

struct Loader::Impl {
  LoaderOptions options;
  std::vector<int64_t> indices;  // the split, in manifest order
  std::vector<int> joints;       // [dataset samples] joint counts, for bucketing
  int64_t per_epoch = 0;

  // Global batch `batch` of `epoch`: indices into the dataset, a pure function of (seed, epoch).
  std::vector<std::vector<int64_t>> epoch_batches(int64_t epoch) const;
  // Cached order of the epoch being read.
  std::mutex order_mutex;
  int64_t cached_epoch = -1;
  std::vector<std::vector<int64_t>> cached;
  std::vector<int64_t> global_batch(int64_t epoch, int64_t batch) {
    std::lock_guard<std::mutex> lock(order_mutex);
    if (cached_epoch != epoch) {
      cached = epoch_batches(epoch);
      cached_epoch = epoch;
    }
    return cached[size_t(batch)];
  }

  // Position `sequence` counts batches from the start of epoch 0.
  Batch produce(const Dataset& dataset, int64_t sequence);

  // Workers fill `ready` with sequences [next_consume, next_consume + prefetch).
  std::mutex mutex;
  std::condition_variable changed;
  std::map<int64_t, Batch> ready;
  std::map<int64_t, std::exception_ptr> failed;
  int64_t next_consume = 0, next_produce = 0;
  bool stopping = false;
  std::vector<std::thread> workers;
  void start(const Dataset& dataset);
  void stop();
};

std::vector<std::vector<int64_t>> Loader::Impl::epoch_batches(int64_t epoch) const {
  std::vector<int64_t> order = indices;
  std::mt19937_64 rng(mix_seed(options.seed, uint64_t(epoch)));
  if (options.shuffle) std::shuffle(order.begin(), order.end(), rng);
  const size_t B = size_t(options.batch_size), chunk = B * kBucketBatches;
  std::vector<std::vector<int64_t>> batches;
  for (size_t begin = 0; begin < order.size(); begin += chunk) {
    const auto first = order.begin() + int64_t(begin);
    const auto last = order.begin() + int64_t(std::min(order.size(), begin + chunk));
    if (options.shuffle)
      std::stable_sort(first, last,
                       [&](int64_t a, int64_t b) { return joints[size_t(a)] < joints[size_t(b)]; });
    for (auto it = first; last - it >= int64_t(B); it += int64_t(B))
      batches.emplace_back(it, it + int64_t(B));
  }
  if (options.shuffle) std::shuffle(batches.begin(), batches.end(), rng);
  return batches;
}

Batch Loader::Impl::produce(const Dataset& dataset, int64_t sequence) {
  const int64_t epoch = sequence / per_epoch, index = sequence % per_epoch;
  const std::vector<int64_t> global = global_batch(epoch, index);
  const int64_t B = int64_t(global.size()), W = options.world_size, r = options.rank;
  std::vector<Sample> samples;
  std::vector<uint64_t> seeds;
  for (int64_t i = r * B / W; i < (r + 1) * B / W; ++i) {
    samples.push_back(dataset.read(global[size_t(i)]));
    seeds.push_back(mix_seed(mix_seed(options.seed, uint64_t(sequence)), uint64_t(i)));
  }
  return collate(std::move(samples), options.batch, seeds);
}

void Loader::Impl::start(const Dataset& dataset) {
  stopping = false;
  next_produce = next_consume;
  for (int w = 0; w < options.workers; ++w)
    workers.emplace_back([this, &dataset] {
      for (;;) {
        int64_t sequence;
        {
          std::unique_lock<std::mutex> lock(mutex);
          changed.wait(lock,
                       [&] { return stopping || next_produce < next_consume + options.prefetch; });
          if (stopping) return;
          sequence = next_produce++;
        }
        try {
          Batch batch = produce(dataset, sequence);
          std::lock_guard<std::mutex> lock(mutex);
          ready.emplace(sequence, std::move(batch));
        } catch (...) {
          std::lock_guard<std::mutex> lock(mutex);
          failed.emplace(sequence, std::current_exception());
        }
        changed.notify_all();
      }
    });
}

void Loader::Impl::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex);
    stopping = true;
  }
  changed.notify_all();
  for (auto& worker : workers) worker.join();
  workers.clear();
  ready.clear();
  failed.clear();
}

Loader::Loader(std::shared_ptr<const Dataset> dataset, LoaderOptions options)
    : dataset_(std::move(dataset)), impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->indices = dataset_->indices(options.split);
  for (const SampleInfo& info : dataset_->samples()) impl_->joints.push_back(info.joints);
  if (options.batch_size < options.world_size)
    throw InputError("train.batch_size " + std::to_string(options.batch_size) +
                     " is smaller than the " + std::to_string(options.world_size) + " processes");
  impl_->per_epoch = int64_t(impl_->indices.size()) / options.batch_size;
  if (impl_->per_epoch == 0)
    throw InputError(dataset_->dir() + ": the " + to_string(options.split) + " split has " +
                     std::to_string(impl_->indices.size()) + " samples, fewer than one batch of " +
                     std::to_string(options.batch_size));
  impl_->start(*dataset_);
}

Loader::~Loader() {
  impl_->stop();
}

Batch Loader::next() {
  Impl& m = *impl_;
  if (m.options.workers == 0) return m.produce(*dataset_, m.next_consume++);
  std::unique_lock<std::mutex> lock(m.mutex);
  const int64_t sequence = m.next_consume;
  m.changed.wait(lock, [&] { return m.ready.count(sequence) || m.failed.count(sequence); });
  if (m.failed.count(sequence)) std::rethrow_exception(m.failed.at(sequence));
  Batch batch = std::move(m.ready.at(sequence));
  m.ready.erase(sequence);
  ++m.next_consume;
  lock.unlock();
  m.changed.notify_all();
  return batch;
}

LoaderState Loader::state() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return {impl_->next_consume / impl_->per_epoch, impl_->next_consume % impl_->per_epoch};
}

void Loader::restore(const LoaderState& state) {
  impl_->stop();
  impl_->next_consume = state.epoch * impl_->per_epoch + state.batch;
  impl_->start(*dataset_);
}

int64_t Loader::batches_per_epoch() const {
  return impl_->per_epoch;
}

Batch load_batch(const Dataset& dataset, const std::vector<int64_t>& indices,
                 const BatchOptions& options, std::vector<uint64_t> seeds) {
  if (seeds.empty()) seeds.assign(indices.size(), 0);
  TORCH_CHECK(seeds.size() == indices.size(), "load_batch: ", seeds.size(), " seeds for ",
              indices.size(), " samples");
  std::vector<Sample> samples;
  for (int64_t i : indices) samples.push_back(dataset.read(i));
  return collate(std::move(samples), options, seeds);
}

}  // namespace skelmo::data
