// The trainer: schedules, per-sample draws, checkpoints, the loop on synthetic batches (resume,
// NaN, interrupt), and `skelmo train` end to end on a tiny built dataset (resume through the CLI,
// two processes against one, a missing or dying peer).
#include <torch/torch.h>

#include <catch2/catch.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "helpers.h"
#include "skelmo/core/config_io.h"
#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/data/build.h"
#include "skelmo/data/dataset.h"
#include "skelmo/model/denoiser.h"
#include "skelmo/model/representation.h"
#include "skelmo/train/checkpoint.h"
#include "skelmo/train/draws.h"
#include "skelmo/train/interrupt.h"
#include "skelmo/train/metrics.h"
#include "skelmo/train/run.h"
#include "skelmo/train/schedule.h"
#include "skelmo/train/trainer.h"

using namespace skelmo;
using namespace skelmo::train;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

Config ci_config() {
  Config config = load_config({"configs/ci.yaml"}).config;
  config.train.steps = 12;
  config.train.log_every = 3;
  config.train.val_every = 5;
  config.train.checkpoint_every = 5;
  config.train.keep_checkpoints = 2;
  return config;
}

SyntheticOptions synthetic_options(const Config& config) {
  SyntheticOptions options;
  options.sizes.batch = config.train.batch_size;
  options.sizes.frames = config.data.frames;
  options.sizes.joints = 5;
  options.sizes.image = config.data.image_size;
  options.sizes.views = config.data.views;
  options.sizes.view_size = config.data.view_size;
  options.sizes.vertices = config.data.vertex_samples;
  options.seed = uint64_t(config.run.seed);
  return options;
}

// A trainer on synthetic batches, alone (world size 1); `val_size` validation samples (0: a
// batch).
SyntheticOptions validation_options(const Config& config, int64_t val_size) {
  auto options = synthetic_options(config);
  if (val_size > 0) options.sizes.batch = val_size;
  return options;
}

struct SyntheticRun {
  Distributed dist{DistributedEnv{}, 10.0, torch::kCPU};
  Trainer trainer;
  SyntheticRun(const Config& config, const std::string& dir,
               std::unique_ptr<BatchSource> source = nullptr, int64_t val_size = 0)
      : trainer(config, source ? std::move(source) : synthetic_source(synthetic_options(config)),
                synthetic_validation_set(validation_options(config, val_size)), dist, dir) {}
};

// The largest weight difference of two models of one architecture, and where it is.
std::pair<double, std::string> worst_difference(const torch::nn::Module& a,
                                                const torch::nn::Module& b) {
  const auto x = a.named_parameters(), y = b.named_parameters();
  REQUIRE(x.size() == y.size());
  std::pair<double, std::string> worst{0.0, ""};
  for (size_t i = 0; i < x.size(); ++i) {
    const double d = (x[i].value() - y[i].value()).abs().max().item<double>();
    if (d > worst.first) worst = {d, x[i].key()};
  }
  return worst;
}

double max_diff(const torch::nn::Module& a, const torch::nn::Module& b) {
  return worst_difference(a, b).first;
}

// A source that hands out a NaN motion at its `bad`-th batch.
class NanSource : public BatchSource {
 public:
  NanSource(std::unique_ptr<BatchSource> inner, int bad) : inner_(std::move(inner)), bad_(bad) {}
  data::Batch next() override {
    auto batch = inner_->next();
    if (++calls_ == bad_) batch.motion.fill_(std::numeric_limits<float>::quiet_NaN());
    return batch;
  }
  nlohmann::json state() const override { return inner_->state(); }
  void restore(const nlohmann::json& s) override { inner_->restore(s); }
  int64_t batches_per_epoch() const override { return inner_->batches_per_epoch(); }

 private:
  std::unique_ptr<BatchSource> inner_;
  int bad_, calls_ = 0;
};

// Always the same batch: for overfitting.
class FixedSource : public BatchSource {
 public:
  explicit FixedSource(data::Batch batch) : batch_(std::move(batch)) {}
  data::Batch next() override { return batch_; }
  nlohmann::json state() const override { return {{"kind", "fixed"}}; }
  void restore(const nlohmann::json&) override {}
  int64_t batches_per_epoch() const override { return 1; }

 private:
  data::Batch batch_;
};

}  // namespace

TEST_CASE("learning rate: warmup, then the paper's x0.99 every 10k steps; EMA decay warmup",
          "[train]") {
  TrainConfig train;
  train.lr = 1e-4;
  train.warmup_steps = 0;
  CHECK(learning_rate(train, 0) == Approx(1e-4));
  CHECK(learning_rate(train, 9999) == Approx(1e-4));
  CHECK(learning_rate(train, 10000) == Approx(0.99e-4));
  CHECK(learning_rate(train, 79999) == Approx(1e-4 * std::pow(0.99, 7)));
  train.warmup_steps = 4;
  CHECK(learning_rate(train, 0) == Approx(0.25e-4));
  CHECK(learning_rate(train, 2) == Approx(0.75e-4));
  CHECK(learning_rate(train, 3) == Approx(1e-4));
  train.ema_decay = 0.999;
  CHECK(ema_decay(train, 0) == Approx(0.1));
  CHECK(ema_decay(train, 90) == Approx(0.91));
  CHECK(ema_decay(train, 100000) == Approx(0.999));
  train.ema_decay = 0.0;
  CHECK(ema_decay(train, 5) == 0.0);
}

TEST_CASE("per-sample draws ignore padding and batch company; mpjpe by hand", "[train]") {
  const DiffusionConfig diffusion;
  const auto info = [](const std::string& id) {
    data::SampleInfo i;
    i.id = id;
    return i;
  };
  // Sample "a" has 3 real joints: alone with J = 3, and padded to J = 6 next to "b".
  const auto alone =
      draw_per_sample({info("a")}, 7, 11, 4, torch::ones({1, 3}, torch::kBool), diffusion, true);
  auto mask = torch::zeros({2, 6}, torch::kBool);
  mask.index_put_({0, torch::indexing::Slice(0, 6)}, true);
  mask.index_put_({1, torch::indexing::Slice(0, 3)}, true);
  const auto pair = draw_per_sample({info("b"), info("a")}, 7, 11, 4, mask, diffusion, true);
  CHECK(pair.t[1].item<int64_t>() == alone.t[0].item<int64_t>());
  CHECK(torch::equal(pair.noise[1].slice(1, 0, 3), alone.noise[0]));
  CHECK(pair.noise[1].slice(1, 3).abs().sum().item<double>() == 0.0);  // zero on padding
  CHECK(!pair.drop.defined());                                         // cond_dropout 0
  // Another step or sample id draws other numbers.
  const auto later =
      draw_per_sample({info("a")}, 7, 12, 4, torch::ones({1, 3}, torch::kBool), diffusion, true);
  CHECK(!torch::equal(later.noise, alone.noise));
  CHECK(!torch::equal(pair.noise[0].slice(1, 0, 3), alone.noise[0]));
  DiffusionConfig regression;
  regression.objective = Objective::regression;
  CHECK(draw_per_sample({info("a")}, 7, 11, 4, torch::ones({1, 3}, torch::kBool), regression, true)
            .t[0]
            .item<int64_t>() == regression.steps - 1);
  // Patch dropout: about its share of samples keep only their tracks, the video dropout wins
  // where both draw, and neither moves the timestep or the noise.
  std::vector<data::SampleInfo> many;
  for (int i = 0; i < 400; ++i) many.push_back(info("s" + std::to_string(i)));
  const auto joints = torch::ones({400, 3}, torch::kBool);
  const auto plain = draw_per_sample(many, 7, 11, 4, joints, diffusion, true);
  DiffusionConfig patches = diffusion;
  patches.patch_dropout = 0.5;
  const auto half = draw_per_sample(many, 7, 11, 4, joints, patches, true);
  CHECK(torch::equal(half.t, plain.t));
  CHECK(torch::equal(half.noise, plain.noise));
  const double kept_tracks =
      (half.drop == model::kDropPatches).to(torch::kDouble).mean().item<double>();
  CHECK(kept_tracks == Approx(0.5).margin(0.1));
  CHECK((half.drop != model::kDropVideo).all().item<bool>());
  patches.cond_dropout = 1.0;
  CHECK((draw_per_sample(many, 7, 11, 4, joints, patches, true).drop == model::kDropVideo)
            .all()
            .item<bool>());
  CHECK(!draw_per_sample(many, 7, 11, 4, joints, patches, false).drop.defined());  // validation

  // Joint errors 3-4-5 (5) and 0 on one frame; the padded frame's error does not count.
  auto truth = torch::zeros({1, 2, 2, 3});
  auto prediction = truth.clone();
  prediction.index_put_({0, 0, 0, 0}, 3.0);
  prediction.index_put_({0, 0, 0, 1}, 4.0);
  prediction.index_put_({0, 1}, 100.0);
  auto frames = torch::zeros({1, 2, 2}, torch::kBool);
  frames.index_put_({0, 0}, true);
  CHECK(mpjpe_per_sample(prediction, truth, frames)[0].item<double>() == Approx(2.5));
}

TEST_CASE("checkpoint: load_model gives the saved outputs; bad files and configs are named",
          "[train]") {
  test::TempDir dir;
  const Config config = ci_config();
  torch::manual_seed(3);
  model::SkelMoModel model(config.model);
  model->eval();
  TrainState state;
  state.step = 42;
  state.data = {{"kind", "synthetic"}, {"batch", 42}};
  create_directories_or_throw(checkpoint_dir(dir.path()), "checkpoints");
  const std::string path = step_checkpoint_path(dir.path(), 42);
  save_checkpoint(path, {&config, &state, model.get(), nullptr, nullptr});
  CHECK(fs::path(path).filename() == "step-00000042.pt");

  const auto batch = synthetic_batch(synthetic_options(config), 0);
  const auto& in = batch.inputs;
  const auto x = torch::randn_like(batch.motion);
  const auto t = torch::full({in.rest.size(0)}, 7, torch::kLong);
  torch::NoGradGuard no_grad;
  const auto expected = model->forward(x, t, in, model->condition(in));
  for (const std::string& where : {path, dir.path()}) {  // a file, or the run directory
    LoadedModel loaded = load_model(where);
    CHECK(loaded.step == 42);
    CHECK(loaded.path == path);
    CHECK(loaded.config == config);
    CHECK(torch::equal(loaded.model->forward(x, t, in, loaded.model->condition(in)), expected));
  }

  CHECK_THROWS_WITH(load_model(dir.path("none.pt")), Contains("none.pt") && Contains("no such"));
  std::ofstream(dir.path("junk.pt")) << "not a checkpoint";
  CHECK_THROWS_AS(load_model(dir.path("junk.pt")), InputError);
  const std::string bytes = test::read_file(path);
  std::ofstream(dir.path("cut.pt"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  CHECK_THROWS_WITH(load_model(dir.path("cut.pt")), Contains("cut.pt") && Contains("damaged"));
  {  // one flipped bit in the middle of the file (inside a weight record): the zip's CRC-32 fails
    std::string flipped = bytes;
    flipped[flipped.size() / 2] ^= 0x04;
    std::ofstream(dir.path("flipped.pt"), std::ios::binary) << flipped;
    CHECK_THROWS_WITH(load_model(dir.path("flipped.pt")),
                      Contains("flipped.pt") && Contains("damaged"));
  }
  test::TempDir empty;
  CHECK_THROWS_WITH(load_model(empty.path()), Contains("has no checkpoint"));
  {  // readable, but one weight is NaN: refused, naming the file and the weight
    model::SkelMoModel damaged(config.model);
    torch::NoGradGuard no_grad;
    const auto named = damaged->named_parameters();
    named[0].value().view(-1)[0] = NAN;
    save_checkpoint(dir.path("nan.pt"), {&config, &state, damaged.get(), nullptr, nullptr});
    CHECK_THROWS_WITH(load_model(dir.path("nan.pt")),
                      Contains("nan.pt") && Contains(named[0].key()) && Contains("NaN or Inf"));
  }

  Config other = config;
  other.train.lr = 0.5;  // training keys do not matter to the model
  other.diffusion.cond_dropout = 0.1;
  CHECK(model_config_mismatch(config, other).empty());
  other.model.dim = 64;
  CHECK(model_config_mismatch(config, other) ==
        "model.dim: the checkpoint has 32, the config has 64");
  other = config;
  other.data.image_size = 64;
  CHECK_THAT(model_config_mismatch(config, other), Contains("data.image_size"));
}

TEST_CASE("export: the EMA weights (or the raw ones) with the config, without the optimizer",
          "[train]") {
  test::TempDir dir;
  const Config config = ci_config();
  torch::manual_seed(4);
  model::SkelMoModel raw(config.model), ema(config.model);
  torch::optim::AdamW optimizer(raw->parameters());
  for (auto& p : raw->parameters()) p.mutable_grad() = torch::ones_like(p);
  optimizer.step();  // the moments exist from the first step on
  TrainState state;
  state.step = 9;
  const std::string path = dir.path("full.pt");
  save_checkpoint(path, {&config, &state, raw.get(), ema.get(), &optimizer});

  const auto weights = [](const torch::nn::Module& m) {
    return torch::nn::utils::parameters_to_vector(m.parameters());
  };
  export_model(load_model(path), dir.path("model.pt"));
  const LoadedModel reloaded = load_model(dir.path("model.pt"));
  CHECK(reloaded.step == 9);
  CHECK(reloaded.config == config);
  CHECK(torch::equal(weights(*reloaded.model), weights(*ema)));
  CHECK_FALSE(CheckpointFile(dir.path("model.pt")).has_ema());
  CHECK(fs::file_size(dir.path("model.pt")) < fs::file_size(path) / 2);
  export_model(load_model(path, false), dir.path("raw.pt"));
  CHECK(torch::equal(weights(*load_model(dir.path("raw.pt")).model), weights(*raw)));

  // Sampling settings layered on at export; what the model depends on refused, nothing written.
  const test::Run layered = test::run_skelmo("export --checkpoint " + path + " --out " +
                                             dir.path("fast.pt") + " --set sample.steps=3");
  REQUIRE(layered.code == 0);
  const LoadedModel fast = load_model(dir.path("fast.pt"));
  CHECK(fast.config.sample.steps == 3);
  CHECK(fast.config.model.dim == config.model.dim);
  CHECK(torch::equal(weights(*fast.model), weights(*ema)));
  const test::Run refused = test::run_skelmo("export --checkpoint " + path + " --out " +
                                             dir.path("x.pt") + " --set model.dim=8");
  CHECK(refused.code == 2);
  CHECK_THAT(refused.err, Contains("model.dim: the checkpoint has"));
  CHECK_FALSE(fs::exists(dir.path("x.pt")));

  const test::Run missing =
      test::run_skelmo("export --checkpoint " + dir.path("none.pt") + " --out " + dir.path("x.pt"));
  CHECK(missing.code == 2);
  CHECK_THAT(missing.err, Contains("none.pt") && Contains("no such file"));
  CHECK_FALSE(fs::exists(dir.path("x.pt")));
  const test::Run both = test::run_skelmo("export --run " + dir.path() + " --checkpoint " + path +
                                          " --out " + dir.path("x.pt"));
  CHECK(both.code == 2);
  CHECK_THAT(both.err, Contains("exactly one of --run DIR and --checkpoint FILE"));
}

TEST_CASE("trainer on synthetic batches: metrics, curves, checkpoints, validation", "[train]") {
  test::TempDir dir;
  Config config = ci_config();
  config.train.lr = 3e-3;
  SyntheticRun run(config, dir.path(), nullptr, 7);  // validated in chunks of 4 and 3
  const TrainResult result = run.trainer.run();
  CHECK(result.step == 12);
  CHECK(!result.interrupted);
  REQUIRE(result.last_validation);
  const auto& v = *result.last_validation;
  CHECK(v.all.count == 7);
  CHECK(v.by_reason.size() == 2);  // the synthetic subset has "seen" and "unseen_family"
  CHECK(v.by_reason.at("seen").count + v.by_reason.at("unseen_family").count == v.all.count);
  CHECK(std::isfinite(v.loss));
  CHECK(v.all.rest > 0.0);
  CHECK(v.all.mpjpe != v.all.swapped);  // the video reaches the samples

  const auto lines = read_metrics(dir.path("metrics.jsonl"));
  int train_lines = 0, val_lines = 0;
  for (const auto& line : lines) {
    if (line.contains("loss")) {
      ++train_lines;
      for (const char* key :
           {"step", "lr", "grad_norm", "steps_per_s", "data_wait_s", "epoch", "train_seconds"})
        CHECK(line.contains(key));
    }
    if (line.contains("mpjpe")) {
      ++val_lines;
      CHECK(line.contains("mpjpe_rest"));
      CHECK(line.contains("mpjpe_swapped"));
      CHECK(line["mpjpe_by"].contains("unseen_family"));
      CHECK_FALSE(line.contains("mpjpe_tracks_alone"));  // no patch dropout
    }
  }
  CHECK(train_lines == 4);  // steps 3, 6, 9, 12
  CHECK(val_lines == 3);    // steps 5, 10, 12
  CHECK(fs::file_size(dir.path("curves.png")) > 1000);

  // Two step checkpoints kept (10 and 12), and the best.
  const auto kept = list_checkpoints(dir.path());
  REQUIRE(kept.size() == 2);
  CHECK(kept[0].first == 10);
  CHECK(kept[1].first == 12);
  REQUIRE(fs::exists(best_checkpoint_path(dir.path())));
  double lowest = 1e9;
  int64_t lowest_step = -1;
  for (const auto& line : lines)
    if (line.contains("mpjpe") && line["mpjpe"].get<double>() < lowest)
      lowest = line["mpjpe"], lowest_step = line["step"];
  const CheckpointFile best(best_checkpoint_path(dir.path()));
  CHECK(best.state().step == lowest_step);
  CHECK(best.state().best_mpjpe == lowest);
  CHECK(result.best_step == lowest_step);
  CHECK(load_model(dir.path()).path == best_checkpoint_path(dir.path()));

  // The EMA weights lag the trained ones; the checkpoint keeps both.
  CHECK(max_diff(*run.trainer.model(), *run.trainer.ema_model()) > 0.0);
  const LoadedModel ema = load_model(kept[1].second, true);
  const LoadedModel raw = load_model(kept[1].second, false);
  CHECK(max_diff(*ema.model, *run.trainer.ema_model()) == 0.0);
  CHECK(max_diff(*raw.model, *run.trainer.model()) == 0.0);

  // Ctrl-C: the next step is the last, with a checkpoint.
  config.train.steps = 20;
  test::TempDir other;
  SyntheticRun interrupted(config, other.path());
  request_interrupt(true);
  const TrainResult stopped = interrupted.trainer.run();
  request_interrupt(false);
  CHECK(stopped.interrupted);
  CHECK(stopped.step == 1);
  CHECK(stopped.checkpoint == step_checkpoint_path(other.path(), 1));
}

TEST_CASE("curves: the unseen family gets its own panel, tracks alone their own line", "[train]") {
  test::TempDir dir;
  const auto count_colour = [](const cv::Mat& image, const cv::Rect& area, cv::Vec3b bgr) {
    int n = 0;
    for (int y = area.y; y < area.y + area.height; ++y)
      for (int x = area.x; x < area.x + area.width; ++x) n += image.at<cv::Vec3b>(y, x) == bgr;
    return n;
  };
  const cv::Vec3b tracks_colour(30, 160, 200);
  std::vector<nlohmann::json> lines;
  for (int step : {10, 20, 30}) {
    lines.push_back({{"step", step}, {"loss", 0.1 / step}});
    lines.push_back({{"step", step},
                     {"val_loss", 0.2 / step},
                     {"mpjpe", 0.08},
                     {"mpjpe_rest", 0.09},
                     {"mpjpe_swapped", 0.1}});
  }
  draw_curves(dir.path("plain.png"), lines);
  const auto plain = cv::imread(dir.path("plain.png"));
  CHECK(plain.cols == 1000);
  CHECK(count_colour(plain, {0, 0, plain.cols, plain.rows}, tracks_colour) == 0);

  for (auto& line : lines)
    if (line.contains("mpjpe")) {
      line["mpjpe_tracks_alone"] = 0.07;
      line["mpjpe_by"]["unseen_family"] = {
          {"mpjpe", 0.07}, {"rest", 0.075}, {"swapped", 0.08}, {"tracks_alone", 0.068}};
    }
  draw_curves(dir.path("unseen.png"), lines);
  const auto unseen = cv::imread(dir.path("unseen.png"));
  REQUIRE(unseen.cols == 1500);
  CHECK(count_colour(unseen, {500, 0, 500, 400}, tracks_colour) > 50);   // all samples
  CHECK(count_colour(unseen, {1000, 0, 500, 400}, tracks_colour) > 50);  // the unseen family
}

TEST_CASE("trainer: a run stopped and resumed ends with the weights of an uninterrupted one",
          "[train]") {
  const Config config = ci_config();  // model dropout 0.1: the per-step seeds matter
  test::TempDir a, b;
  SyntheticRun whole(config, a.path());
  CHECK(whole.trainer.run().step == 12);

  {
    SyntheticRun first(config, b.path());
    const TrainResult r = first.trainer.run([](int64_t step) { return step == 7; });
    CHECK(r.interrupted);
    CHECK(r.step == 7);
  }
  SyntheticRun second(config, b.path());
  second.trainer.resume(latest_checkpoint(b.path()));
  CHECK(second.trainer.step() == 7);
  CHECK(second.trainer.run().step == 12);
  CHECK(max_diff(*whole.trainer.model(), *second.trainer.model()) == 0.0);
  CHECK(max_diff(*whole.trainer.ema_model(), *second.trainer.ema_model()) == 0.0);

  // metrics.jsonl: the loss and MPJPE lines of the uninterrupted run, the stop line (step 7)
  // aside.
  std::vector<std::pair<int64_t, double>> x, y;
  for (const auto& line : read_metrics(a.path("metrics.jsonl")))
    x.emplace_back(line["step"], line.value("loss", line.value("mpjpe", -1.0)));
  for (const auto& line : read_metrics(b.path("metrics.jsonl")))
    if (line["step"] != 7)
      y.emplace_back(line["step"], line.value("loss", line.value("mpjpe", -1.0)));
  REQUIRE(x.size() == y.size());
  for (size_t i = 0; i < x.size(); ++i) {
    CHECK(x[i].first == y[i].first);
    if (x[i].first != 9) CHECK(x[i].second == y[i].second);  // 9 averages over 8-9 vs 7-9
  }
}

TEST_CASE("trainer: a NaN loss stops with the step named; the last checkpoint stays good",
          "[train]") {
  test::TempDir dir;
  const Config config = ci_config();
  SyntheticRun run(config, dir.path(),
                   std::make_unique<NanSource>(synthetic_source(synthetic_options(config)), 7));
  CHECK_THROWS_WITH(run.trainer.run(), Contains("training loss") && Contains("nan at step 7") &&
                                           Contains("step-00000005.pt"));
  const auto kept = list_checkpoints(dir.path());
  REQUIRE(kept.size() == 1);
  CHECK(kept[0].first == 5);
  const LoadedModel good = load_model(kept[0].second);
  for (const auto& p : good.model->parameters()) CHECK(torch::isfinite(p).all().item<bool>());
}

TEST_CASE("resume may change train.steps (not below the step) and run.*, nothing else", "[train]") {
  const Config run = ci_config();  // train.steps 12
  Config given = run;
  given.train.steps = 40;
  given.run.threads = 1;
  CHECK(resume_config_mismatch(run, 7, given).empty());
  given.train.steps = 8;
  CHECK(resume_config_mismatch(run, 7, given).empty());
  given.train.steps = 5;
  CHECK_THAT(resume_config_mismatch(run, 7, given),
             Contains("train.steps is 5 here, below the checkpoint's step 7"));
  given = run;
  given.train.lr = 0.5;
  CHECK_THAT(resume_config_mismatch(run, 7, given), Contains("train.lr is 0.5 here but 0.0001"));
  given = run;
  given.run.seed = 9;
  CHECK_THAT(resume_config_mismatch(run, 7, given), Contains("run.seed"));
}

TEST_CASE("a run --from a checkpoint may change all but what fixes the model's meaning",
          "[train]") {
  const Config run = ci_config();  // train.steps 12
  Config given = run;
  given.train.lr = 0.5;
  given.data.topology_augment = 0.2;
  given.diffusion.cond_dropout = 0.1;  // how training drops the video, not what the net computes
  given.run.seed = 9;
  CHECK(branch_config_mismatch(run, 7, given).empty());
  given.train.steps = 5;
  CHECK_THAT(branch_config_mismatch(run, 7, given),
             Contains("train.steps is 5 here, below the checkpoint's step 7"));
  given = run;
  given.model.dim = 64;
  CHECK_THAT(branch_config_mismatch(run, 7, given), Contains("model.dim is 64 here but 32"));
  given = run;
  given.diffusion.steps = 100;
  CHECK_THAT(branch_config_mismatch(run, 7, given), Contains("diffusion.steps"));
  given = run;
  given.data.image_size = run.data.image_size * 2;  // the model was built for its image size
  CHECK_THAT(branch_config_mismatch(run, 7, given), Contains("data.image_size"));
}

// `skelmo train` end to end, on one tiny dataset built on first use (ci sizes, 16 zoo samples).
namespace {

const std::string& ci_dataset() {
  static test::TempDir dir;
  static const std::string path = [] {
    Config config = load_config({"configs/ci.yaml"}).config;
    config.data.max_joints = 64;
    config.data.val_fraction = 0.2;
    config.data.shard_size = 4;
    data::BuildOptions options;
    options.out = dir.path("ds");
    options.count = 16;
    data::build_dataset(config, options);
    return dir.path("ds");
  }();
  return path;
}

std::string train_args(const std::string& run_dir, const std::string& extra = "") {
  return "train -c configs/ci.yaml --set data.root=" + ci_dataset() + " --run-dir " + run_dir +
         " " + extra;
}

// A port that was free a moment ago on 127.0.0.1.
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
  socklen_t size = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &size);
  ::close(fd);
  return ntohs(addr.sin_port);
}

// `skelmo ARGS` as rank `rank` of `world` processes on loopback, in the background of a script.
std::string rank_command(int rank, int world, int port, const std::string& args,
                         const std::string& log) {
  return "env MASTER_ADDR=127.0.0.1 MASTER_PORT=" + std::to_string(port) +
         " WORLD_SIZE=" + std::to_string(world) + " RANK=" + std::to_string(rank) +
         " LOCAL_RANK=" + std::to_string(rank) + " LOCAL_WORLD_SIZE=" + std::to_string(world) +
         " timeout 300 " + SKELMO_BINARY + " " + args + " >" + log + ".out 2>" + log + ".err";
}

int run_script(const test::TempDir& dir, const std::string& script) {
  const std::string path = dir.write("script.sh", "set -u\n" + script + "\n");
  const int status = std::system(("bash " + path + " 2>" + path + ".err").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<double> grad_norms(const std::string& run_dir) {
  std::vector<double> out;
  for (const auto& line : read_metrics(run_dir + "/metrics.jsonl"))
    if (line.contains("grad_norm")) out.push_back(line["grad_norm"]);
  return out;
}

}  // namespace

TEST_CASE("validation windows: fixed, anywhere in the clip, partners' videos their own",
          "[train]") {
  const auto dataset = data::Dataset::open(ci_dataset());
  Config config = load_config({"configs/ci.yaml"}).config;
  config.data.root = ci_dataset();
  config.data.frames = 3;  // windows of 3 frames in clips of 8: starts 0..5
  config.train.val_samples = 64;
  const ValidationSet set = validation_set(*dataset, config, 0, 1);
  const ValidationSet again = validation_set(*dataset, config, 0, 1);
  const int64_t n = set.batch.size();
  REQUIRE(n >= 2);
  CHECK(torch::equal(set.batch.motion, again.batch.motion));
  std::set<int64_t> starts;
  for (int64_t p = 0; p < n; ++p) {
    const auto& all = dataset->samples();
    const auto it = std::find_if(all.begin(), all.end(), [&](const data::SampleInfo& info) {
      return info.id == set.batch.infos[size_t(p)].id;
    });
    REQUIRE(it != all.end());
    const data::Sample s = dataset->read(int64_t(it - all.begin()));
    const int64_t Js = s.num_joints(), Ls = s.num_frames();
    const auto clip = torch::from_blob(const_cast<float*>(s.positions.data()), {Ls, Js, 3});
    int64_t found = -1;
    for (int64_t start = 0; start + 3 <= Ls && found < 0; ++start)
      if (torch::equal(clip.slice(0, start, start + 3), set.batch.motion[p].slice(1, 0, Js)))
        found = start;
    CHECK(found >= 0);
    starts.insert(found);
    CHECK(torch::equal(set.swapped_video[p], set.batch.inputs.video[(p + 1) % n]));
  }
  CHECK(starts.size() > 1);  // not all first frames
}

TEST_CASE("skelmo train: configs/ci.yaml end to end, and what a run directory refuses",
          "[train][cli][slow]") {
  test::TempDir runs;
  const std::string a = runs.path("a");
  const test::Run r = test::run_skelmo(train_args(a));
  INFO(r.err);
  REQUIRE(r.code == 0);
  for (const char* file : {"config.yaml", "layers.yaml", "meta.json", "skelmo.log", "metrics.jsonl",
                           "curves.png", "checkpoints/step-00000020.pt", "checkpoints/best.pt"})
    CHECK(fs::exists(a + "/" + file));
  const auto dataset = data::Dataset::open(ci_dataset());
  std::set<std::string> reasons;
  for (auto i : dataset->indices(Split::val))
    reasons.insert(dataset->samples()[size_t(i)].split_reason);
  const auto lines = read_metrics(a + "/metrics.jsonl");
  REQUIRE(lines.back().contains("mpjpe_by"));
  for (const auto& reason : reasons) CHECK(lines.back()["mpjpe_by"].contains(reason));
  const LoadedModel loaded = load_model(a);
  CHECK(loaded.config.data.root == ci_dataset());

  const test::Run again = test::run_skelmo(train_args(a + "/"));
  CHECK(again.code == 2);
  CHECK_THAT(again.err, Contains("not empty") && Contains("--resume"));
  const test::Run changed = test::run_skelmo(train_args(a, "--resume --set train.lr=0.5"));
  CHECK(changed.code == 2);
  CHECK_THAT(changed.err, Contains("train.lr"));
  const test::Run nothing = test::run_skelmo(train_args(runs.path("b"), "--resume"));
  CHECK(nothing.code == 2);
  CHECK_THAT(nothing.err, Contains("no checkpoint"));
  // A data.root that is not a dataset is named, and no run directory is left to block a retry.
  const test::Run no_data =
      test::run_skelmo(train_args(runs.path("c"), "--set data.root=" + runs.path("nowhere")));
  CHECK(no_data.code == 2);
  CHECK_THAT(no_data.err, Contains("nowhere") && Contains("not a dataset"));
  CHECK_FALSE(fs::exists(runs.path("c")));
}

TEST_CASE("skelmo train --resume ends with the weights of an uninterrupted run",
          "[train][cli][slow]") {
  test::TempDir runs;
  const std::string whole = runs.path("whole"), parts = runs.path("parts");
  REQUIRE(test::run_skelmo(train_args(whole)).code == 0);
  REQUIRE(test::run_skelmo(train_args(parts, "--set train.steps=13")).code == 0);
  // The run's own config.yaml, with train.steps raised.
  const test::Run resumed =
      test::run_skelmo("train --run-dir " + parts + " --resume --set train.steps=20");
  INFO(resumed.err);
  REQUIRE(resumed.code == 0);
  const LoadedModel x = load_model(whole + "/checkpoints/step-00000020.pt", false);
  const LoadedModel y = load_model(parts + "/checkpoints/step-00000020.pt", false);
  CHECK(max_diff(*x.model, *y.model) == 0.0);
  CHECK(max_diff(*load_model(whole + "/checkpoints/step-00000020.pt", true).model,
                 *load_model(parts + "/checkpoints/step-00000020.pt", true).model) == 0.0);
  CHECK(y.config.train.steps == 20);
}

// Every checkpoint in the run's folder opens whole (checksums, config, state); temporaries aside.
void check_checkpoints_whole(const std::string& run) {
  for (const auto& entry : fs::directory_iterator(checkpoint_dir(run))) {
    const std::string name = entry.path().filename().string();
    if (name.find(".tmp") != std::string::npos) continue;
    INFO(name);
    CHECK_NOTHROW(CheckpointFile(entry.path().string()));
  }
}

TEST_CASE("skelmo train killed (SIGKILL) at random moments: whole checkpoints, the same weights",
          "[train][cli][slow][faults]") {
  test::TempDir runs;
  const std::string whole = runs.path("whole"), parts = runs.path("parts");
  const std::string every = "--set train.checkpoint_every=2";  // many moments inside a save
  const auto start = std::chrono::steady_clock::now();
  REQUIRE(test::run_skelmo(train_args(whole, every)).code == 0);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  int killed = 0;
  for (const double moment : test::random_moments(3, 0.3, seconds)) {
    INFO("killed after " << moment << " of " << seconds << " s");
    const bool resume = fs::exists(parts) && !latest_checkpoint(parts).empty();
    if (!resume) fs::remove_all(parts);  // killed before its first checkpoint: start again
    killed += test::run_skelmo_killed_after(
        resume ? "train --run-dir " + parts + " --resume" : train_args(parts, every), moment);
    if (fs::exists(checkpoint_dir(parts))) check_checkpoints_whole(parts);
  }
  INFO(killed << " of 3 runs killed");
  if (!fs::exists(parts) || latest_checkpoint(parts).empty()) {
    fs::remove_all(parts);
    REQUIRE(test::run_skelmo(train_args(parts, every)).code == 0);
  } else {
    const test::Run resumed = test::run_skelmo("train --run-dir " + parts + " --resume");
    INFO(resumed.err);
    REQUIRE(resumed.code == 0);
  }
  CHECK(max_diff(*load_model(whole + "/checkpoints/step-00000020.pt", false).model,
                 *load_model(parts + "/checkpoints/step-00000020.pt", false).model) == 0.0);
}

TEST_CASE("skelmo train on a full disk: exit 2 naming the checkpoint, no temporary left",
          "[train][cli][faults]") {
  test::TempDir runs;
  const std::string run = runs.path("run");
  const test::Run r = test::run_skelmo_file_limit(train_args(run), 200);  // under one checkpoint
  CHECK(r.code == 2);
  CHECK_THAT(r.err, Contains("step-00000010.pt") && Contains("write failed"));
  CHECK(fs::is_empty(checkpoint_dir(run)));
}

TEST_CASE("skelmo train --from: a new run from another's checkpoint, refused with nothing written",
          "[train][cli][slow]") {
  test::TempDir runs;
  const std::string whole = runs.path("whole"), first = runs.path("first");
  const std::string branch = runs.path("branch");
  REQUIRE(test::run_skelmo(train_args(whole)).code == 0);
  REQUIRE(test::run_skelmo(train_args(first, "--set train.steps=13")).code == 0);
  const std::string from = first + "/checkpoints/step-00000013.pt";
  // The same config: the branch is the uninterrupted run from step 13 on.
  const test::Run r = test::run_skelmo(train_args(branch, "--from " + from));
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(max_diff(*load_model(whole + "/checkpoints/step-00000020.pt", false).model,
                 *load_model(branch + "/checkpoints/step-00000020.pt", false).model) == 0.0);
  const auto lines = read_metrics(branch + "/metrics.jsonl");
  REQUIRE(!lines.empty());
  CHECK(lines.front()["step"].get<int64_t>() > 13);
  CHECK(fs::exists(branch + "/checkpoints/best.pt"));  // its own best, not the first run's

  // Another augmentation is a branch; another model is not, nor an exported one, nor --resume.
  CHECK(test::run_skelmo(
            train_args(runs.path("still"), "--from " + from + " --set data.topology_augment=0.5"))
            .code == 0);
  const test::Run model =
      test::run_skelmo(train_args(runs.path("m"), "--from " + from + " --set model.dim=64"));
  CHECK(model.code == 2);
  CHECK_THAT(model.err, Contains("model.dim is 64 here but 32"));
  REQUIRE(test::run_skelmo("export --run " + first + " --out " + runs.path("model.pt")).code == 0);
  const test::Run exported =
      test::run_skelmo(train_args(runs.path("e"), "--from " + runs.path("model.pt")));
  CHECK(exported.code == 2);
  CHECK_THAT(exported.err, Contains("exported model"));
  const test::Run both = test::run_skelmo(train_args(first, "--resume --from " + from));
  CHECK(both.code == 2);
  CHECK_THAT(both.err, Contains("give one of them"));
  for (const char* refused : {"m", "e"}) CHECK(!fs::exists(runs.path(refused)));
}

TEST_CASE("skelmo train --weights: a new run from another's weights, the modules it adds fresh",
          "[train][cli]") {
  test::TempDir runs;
  const std::string first = runs.path("first");
  REQUIRE(test::run_skelmo(train_args(first, "--set train.steps=13")).code == 0);
  const std::string from = first + "/checkpoints/step-00000013.pt";
  // The checkpoint's EMA weights land in every parameter both models have; the tracks module is
  // what it lacks.
  const LoadedModel ema = load_model(from, true);
  ModelConfig with_tracks = ema.config.model;
  with_tracks.tracks = true;
  model::SkelMoModel tracked(with_tracks);
  CHECK(CheckpointFile(from).load_matching(*tracked) ==
        std::vector<std::string>{"track_in.weight", "track_in.bias"});
  const auto mine = tracked->named_parameters();
  for (const auto& p : ema.model->named_parameters()) CHECK(torch::equal(p.value(), mine[p.key()]));

  const std::string t = runs.path("t");
  const test::Run r = test::run_skelmo(
      train_args(t, "--weights " + from + " --set model.tracks=true --set train.steps=5"));
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK_THAT(test::read_file(t + "/skelmo.log"), Contains("track_in.weight"));
  CHECK(load_model(t + "/checkpoints/step-00000005.pt").config.model.tracks);
  // Another width does not fit; nor may --weights come with --from. Nothing is written.
  const test::Run wide =
      test::run_skelmo(train_args(runs.path("w"), "--weights " + from + " --set model.dim=64"));
  CHECK(wide.code == 2);
  CHECK_THAT(wide.err, Contains("--weights") && Contains("in the model of this config"));
  const test::Run both =
      test::run_skelmo(train_args(runs.path("b"), "--weights " + from + " --from " + from));
  CHECK(both.code == 2);
  CHECK_THAT(both.err, Contains("give one of them"));
  for (const char* refused : {"w", "b"}) CHECK(!fs::exists(runs.path(refused)));
}

TEST_CASE("skelmo train: two processes on loopback reach the weights of one with the whole batch",
          "[train][cli]") {
  test::TempDir dir;
  // No dropout: its masks are drawn per rank. At train.lr 1e-4 three steps move the weights
  // by ~3e-4; the two runs differ by < 1e-6, most in the attention key biases, whose gradient
  // is zero but for rounding (AdamW turns rounding noise into lr-sized steps: at lr 3e-3 they
  // differ by 4e-5).
  const std::string extra =
      "--set train.steps=3 --set train.log_every=1 --set train.lr=1e-4 --set model.dropout=0 "
      "--set run.threads=1 --set train.val_every=100 --set train.checkpoint_every=100";
  const std::string one = dir.path("one"), two = dir.path("two");
  const int port = free_port();
  // Started as the README says: scripts/train_distributed.sh sets the c10d variables.
  const test::Run launched = test::run_command(
      "timeout 300 scripts/train_distributed.sh 2 --port " + std::to_string(port) + " -- " +
      SKELMO_BINARY + " " + train_args(two, extra));
  INFO(launched.err);
  REQUIRE(launched.code == 0);
  CHECK_THAT(launched.err, Contains("rank 0 of 2 joined"));
  REQUIRE(test::run_skelmo(train_args(one, extra)).code == 0);
  CHECK_FALSE(fs::exists(dir.path("two/checkpoints/step-00000003.pt.tmp")));
  const LoadedModel single = load_model(one + "/checkpoints/step-00000003.pt", false);
  const LoadedModel pair = load_model(two + "/checkpoints/step-00000003.pt", false);
  const auto worst = worst_difference(*single.model, *pair.model);
  INFO("largest difference in " << worst.second);
  CHECK(worst.first < 1e-5);
  torch::manual_seed(uint64_t(single.config.run.seed));
  const model::SkelMoModel initial(single.config.model);
  CHECK(max_diff(*single.model, *initial) > 1e-4);  // the weights did move
  const auto a = grad_norms(one), b = grad_norms(two);
  REQUIRE(a.size() == 3);
  REQUIRE(b.size() == 3);
  for (size_t i = 0; i < a.size(); ++i) CHECK(b[i] == Approx(a[i]).epsilon(1e-4));
}

TEST_CASE("skelmo train: a peer that never comes or dies fails the others, with the reason",
          "[train][cli]") {
  test::TempDir dir;
  // Rank 1 never starts: rank 0 gives up after train.dist_timeout.
  const int code =
      run_script(dir, rank_command(0, 2, free_port(),
                                   train_args(dir.path("alone"), "--set train.dist_timeout=1"),
                                   dir.path("a")));
  CHECK(code == 1);
  CHECK_THAT(test::read_file(dir.path("a.err")),
             Contains("rank 0 of 2 could not join the group") && Contains("within 1 s"));

  // Rank 1 is killed after the first step: rank 0 sees the connection close.
  const int port = free_port();
  const std::string run = dir.path("killed");
  const std::string args =
      train_args(run, "--set run.threads=1 --set train.steps=100000 --set train.log_every=1");
  const int killed = run_script(
      dir, rank_command(1, 2, port, args, dir.path("k1")) + " & p1=$!\n" +
               rank_command(0, 2, port, args, dir.path("k0")) + " & p0=$!\n" +
               "for i in $(seq 1200); do [ -s " + run +
               "/metrics.jsonl ] && break; sleep 0.1; done\n" +
               "kill -9 $(pgrep -P $p1)\nwait $p0");  // p1 is `timeout`; its child is skelmo
  CHECK(killed == 1);
  CHECK_THAT(test::read_file(dir.path("k0.err")),
             Contains("distributed: rank 0 of 2") && Contains("a peer process died"));
}

TEST_CASE("patch dropout: validation also samples with the tracks alone", "[train]") {
  test::TempDir dir;
  Config config = ci_config();
  config.train.steps = 5;
  config.train.val_every = 5;
  config.model.tracks = true;
  config.diffusion.patch_dropout = 0.5;
  SyntheticRun run(config, dir.path(), nullptr, 7);
  const TrainResult result = run.trainer.run();
  REQUIRE(result.last_validation);
  const auto& v = *result.last_validation;
  REQUIRE(v.all.tracks_alone);
  CHECK(*v.all.tracks_alone > 0.0);
  CHECK(*v.all.tracks_alone != v.all.mpjpe);  // the patches are gone
  for (const auto& [reason, g] : v.by_reason) CHECK(g.tracks_alone);
  const auto lines = read_metrics(dir.path("metrics.jsonl"));
  REQUIRE(lines.back().contains("mpjpe_tracks_alone"));
  CHECK(lines.back()["mpjpe_tracks_alone"] == *v.all.tracks_alone);
  CHECK(lines.back()["mpjpe_by"]["unseen_family"].contains("tracks_alone"));
}

TEST_CASE("model.representation=search_offset: validation holds the searched root, swaps it too",
          "[train]") {
  Config config = ci_config();
  config.model.representation = Representation::search_offset;
  config.diffusion.prediction = Prediction::x0;
  const data::Batch batch = synthetic_batch(synthetic_options(config), 0);
  const int64_t B = batch.size(), L = batch.motion.size(1);
  REQUIRE(B > 1);
  // Sample b moved along x by 0.1 (b + 1) per frame.
  auto roots = torch::eye(3, 4).repeat({B, L, 1, 1});
  for (int64_t b = 0; b < B; ++b)
    for (int64_t l = 0; l < L; ++l) roots[b][l][0][3] = 0.1f * float((b + 1) * l);
  ValidationSet validation;
  validation.batch = batch;
  validation.batch.inputs.roots = roots;
  validation.swapped_video = torch::roll(batch.inputs.video, -1, 0);
  validation.swapped_roots = torch::roll(roots, -1, 0);
  validation.reasons = {"seen", "unseen_family"};
  validation.total = B;
  // A model whose output layer is zero predicts x0 = 0: its samples are their origins.
  torch::manual_seed(1);
  model::SkelMoModel model(config.model);
  {
    torch::NoGradGuard no_grad;
    model->out->weight.zero_();
    model->out->bias.zero_();
  }
  const diffusion::GaussianDiffusion diffusion(config.diffusion);
  Distributed alone(DistributedEnv{}, 10.0, torch::kCPU);
  const ValidationResult v = validate(*model, diffusion, validation, config, alone, torch::kCPU);
  const auto& in = batch.inputs;
  const auto mask = model::SkelMoModelImpl::motion_mask(in);
  const auto mean = [&](const torch::Tensor& motion) {
    return mpjpe_per_sample(motion, batch.motion, mask).mean().item<double>();
  };
  const double origin = mean(model::moved_rest(roots, in.rest, in.joint_mask));
  const double swapped = mean(model::moved_rest(validation.swapped_roots, in.rest, in.joint_mask));
  REQUIRE(v.all.origin);
  CHECK(*v.all.origin == Approx(origin).epsilon(1e-6));
  CHECK(v.all.mpjpe == Approx(origin).epsilon(1e-5));
  CHECK(v.all.swapped == Approx(swapped).epsilon(1e-5));
  CHECK(v.all.rest == Approx(mean(in.rest.unsqueeze(1).expand_as(batch.motion))).epsilon(1e-6));
  CHECK(origin > v.all.rest);  // the synthetic motion stays near the rest pose
  for (const auto& [reason, g] : v.by_reason) CHECK(g.origin);
  CHECK(v.to_json(3)["mpjpe_origin"] == *v.all.origin);
  // Other representations report no origin.
  config.model.representation = Representation::rest_offset;
  model::SkelMoModel offset(config.model);
  CHECK_FALSE(validate(*offset, diffusion, validation, config, alone, torch::kCPU).all.origin);
}

TEST_CASE("trainer: one batch is learned until its samples beat the rest pose", "[train]") {
  Config config = ci_config();
  config.diffusion.objective = Objective::regression;  // one step: the quickest to learn
  config.train.steps = 80;
  config.train.lr = 3e-3;
  config.train.ema_decay = 0.0;
  config.train.val_every = 80;
  config.train.checkpoint_every = 80;
  config.model.dropout = 0.0;
  const data::Batch batch = synthetic_batch(synthetic_options(config), 0);
  ValidationSet validation;
  validation.batch = batch;
  validation.swapped_video = torch::roll(batch.inputs.video, -1, 0);
  validation.reasons = {"seen", "unseen_family"};
  validation.total = batch.size();
  test::TempDir dir;
  Distributed alone(DistributedEnv{}, 10.0, torch::kCPU);
  Trainer trainer(config, std::make_unique<FixedSource>(batch), validation, alone, dir.path());
  const TrainResult result = trainer.run();
  std::vector<double> losses;
  for (const auto& line : read_metrics(dir.path("metrics.jsonl")))
    if (line.contains("loss")) losses.push_back(line["loss"]);
  REQUIRE(losses.size() > 2);
  CHECK(losses.back() < 0.1 * losses.front());
  REQUIRE(result.last_validation);
  const auto& v = result.last_validation->all;
  CHECK(v.mpjpe < v.rest);
}

TEST_CASE("skelmo train: Ctrl-C saves a checkpoint and exits 130; --resume continues from it",
          "[train][cli]") {
  test::TempDir dir;
  const std::string run = dir.path("run");
  const std::string args = train_args(run, "--set train.steps=100000 --set train.log_every=1");
  const int code = run_script(
      dir, "timeout 300 " + std::string(SKELMO_BINARY) + " " + args + " >" + dir.path("out") +
               " 2>" + dir.path("err") + " & p=$!\n" + "for i in $(seq 1200); do [ -s " + run +
               "/metrics.jsonl ] && break; sleep 0.1; done\n" +
               "kill -INT $(pgrep -P $p)\nwait $p");  // $p is `timeout`; its child is skelmo
  INFO(test::read_file(dir.path("err")));
  CHECK(code == 130);  // not 0: a script must not take a stopped run for a finished one
  CHECK_THAT(test::read_file(dir.path("err")), Contains("--resume"));
  const std::string last = latest_checkpoint(run);
  REQUIRE(!last.empty());
  const int64_t step = CheckpointFile(last).state().step;
  CHECK(step >= 1);
  const test::Run resumed = test::run_skelmo(
      "train --run-dir " + run + " --resume --set train.steps=" + std::to_string(step + 2));
  CHECK(resumed.code == 0);
  CHECK(CheckpointFile(latest_checkpoint(run)).state().step == step + 2);
}
