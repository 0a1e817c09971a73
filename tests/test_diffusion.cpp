#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <cmath>

#include "skelmo/diffusion/gaussian.h"
#include "skelmo/diffusion/sampler.h"

using namespace skelmo;
using namespace skelmo::diffusion;

namespace {

DiffusionConfig make_config(Schedule schedule, int64_t steps,
                            Prediction prediction = Prediction::eps) {
  DiffusionConfig config;
  config.schedule = schedule;
  config.steps = steps;
  config.prediction = prediction;
  return config;
}

double max_abs(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<double>();
}

// The exact network output for data that is always x0: what a perfect denoiser returns.
DenoiseFn oracle(const GaussianDiffusion& diffusion, const torch::Tensor& x0) {
  return [&diffusion, x0](const torch::Tensor& x_t, const torch::Tensor& t, const torch::Tensor&) {
    const auto ab = diffusion.alpha_bar(t, x_t);
    const auto eps = (x_t - ab.sqrt() * x0) / (1.0 - ab).sqrt();
    return diffusion.target(x0, t, eps);
  };
}

}  // namespace

TEST_CASE("cosine and linear schedules match their closed forms", "[diffusion]") {
  const int64_t T = 1000;
  const GaussianDiffusion cosine(make_config(Schedule::cosine, T));
  const double pi = std::acos(-1.0);
  const auto f = [&](double t) {
    const double c = std::cos((t / T + 0.008) / 1.008 * pi / 2);
    return c * c;
  };
  const auto ab = cosine.alphas_cumprod();
  REQUIRE(ab.sizes() == torch::IntArrayRef({T}));
  for (int64_t t : {0, 1, 10, 250, 500, 900, 990})
    CHECK(ab[t].item<double>() == Approx(f(double(t + 1)) / f(0.0)).epsilon(1e-9));
  CHECK(cosine.betas().max().item<double>() == Approx(0.999));  // the last beta is clipped
  CHECK((cosine.betas() > 0).all().item<bool>());

  DiffusionConfig lin_config = make_config(Schedule::linear, T);
  const GaussianDiffusion linear(lin_config);
  const auto betas = linear.betas();
  CHECK(betas[0].item<double>() == Approx(1e-4));
  CHECK(betas[T - 1].item<double>() == Approx(0.02));
  CHECK(betas[500].item<double>() == Approx(1e-4 + (0.02 - 1e-4) * 500.0 / 999.0));
  double product = 1.0;
  for (int64_t t = 0; t < 100; ++t) product *= 1.0 - betas[t].item<double>();
  CHECK(linear.alphas_cumprod()[99].item<double>() == Approx(product).epsilon(1e-12));
}

TEST_CASE("q_sample and the eps, x0 and v conversions invert each other", "[diffusion]") {
  torch::manual_seed(0);
  const auto x0 = torch::randn({3, 4, 5, 3}, torch::kDouble);
  const auto noise = torch::randn_like(x0);
  const auto t = torch::tensor({0, 400, 999}, torch::kLong);
  for (Prediction prediction : {Prediction::eps, Prediction::x0, Prediction::v}) {
    const GaussianDiffusion diffusion(make_config(Schedule::cosine, 1000, prediction));
    const auto x_t = diffusion.q_sample(x0, t, noise);
    const double ab = diffusion.alphas_cumprod()[400].item<double>();
    CHECK(max_abs(x_t[1], std::sqrt(ab) * x0[1] + std::sqrt(1 - ab) * noise[1]) < 1e-12);
    const auto target = diffusion.target(x0, t, noise);
    // t = 999 has alpha_bar ~ 1e-9: x0 from eps is ill-conditioned there, so compare t < 999.
    const auto keep = torch::tensor({0, 1}, torch::kLong);
    CHECK(max_abs(diffusion.predict_x0(x_t, t, target).index_select(0, keep),
                  x0.index_select(0, keep)) < 1e-6);
    CHECK(max_abs(diffusion.predict_eps(x_t, t, target).index_select(0, keep),
                  noise.index_select(0, keep)) < 1e-6);
  }
}

TEST_CASE("the masked loss ignores padded entries", "[diffusion]") {
  const auto target = torch::zeros({2, 3, 4, 3});
  auto output = torch::ones({2, 3, 4, 3});
  auto mask = torch::ones({2, 3, 4}, torch::kBool);
  CHECK(GaussianDiffusion::masked_mse(output, target, mask).item<double>() == Approx(1.0));
  mask.index_put_({1, torch::indexing::Slice(), 3}, false);
  output.index_put_({1, torch::indexing::Slice(), 3}, 100.0);  // padding: any value
  CHECK(GaussianDiffusion::masked_mse(output, target, mask).item<double>() == Approx(1.0));
  output.index_put_({0, 0, 0}, 3.0);  // a real joint: 3 entries of error 9 instead of 1
  const double expected = (double(2 * 3 * 4 - 3) * 3 + 3 * 9 - 3 * 1) / double((2 * 3 * 4 - 3) * 3);
  CHECK(GaussianDiffusion::masked_mse(output, target, mask).item<double>() == Approx(expected));
}

TEST_CASE("respaced timesteps run from T-1 down to 0", "[diffusion]") {
  CHECK(respaced_timesteps(1000, 1) == std::vector<int64_t>{999});
  CHECK(respaced_timesteps(1000, 2) == std::vector<int64_t>{999, 0});
  const auto ten = respaced_timesteps(1000, 10);
  REQUIRE(ten.size() == 10);
  CHECK(ten.front() == 999);
  CHECK(ten.back() == 0);
  CHECK(std::is_sorted(ten.rbegin(), ten.rend()));
  CHECK(respaced_timesteps(5, 50).size() == 5);
}

TEST_CASE("DDIM and DDPM with an exact denoiser recover x0", "[diffusion]") {
  torch::manual_seed(1);
  const auto x0 = torch::randn({2, 3, 4, 3}, torch::kDouble) * 0.5;
  auto mask = torch::ones({2, 3, 4}, torch::kBool);
  mask.index_put_({1, torch::indexing::Slice(), 3}, false);
  const auto expected = x0 * mask.unsqueeze(-1).to(torch::kDouble);
  for (Prediction prediction : {Prediction::eps, Prediction::x0, Prediction::v}) {
    for (Schedule schedule : {Schedule::cosine, Schedule::linear}) {
      const GaussianDiffusion diffusion(make_config(schedule, 200, prediction));
      const auto denoise = oracle(diffusion, x0);
      const auto x_T = torch::randn_like(x0);
      for (Sampler sampler : {Sampler::ddim, Sampler::ddpm}) {
        for (int64_t steps : {1, 7, 200}) {
          SampleOptions options;
          options.sampler = sampler;
          options.steps = steps;
          const auto x = sample(diffusion, denoise, x_T, mask, options);
          INFO("prediction " << int(prediction) << " sampler " << int(sampler) << " steps "
                             << steps);
          CHECK(max_abs(x, expected) < 1e-6);
        }
      }
    }
  }
}

TEST_CASE("DDIM with eta 0 is deterministic and eta 1 is not", "[diffusion]") {
  torch::manual_seed(2);
  const GaussianDiffusion diffusion(make_config(Schedule::cosine, 100));
  const auto weight = torch::randn({3, 3}) * 0.3;
  const DenoiseFn denoise = [&](const torch::Tensor& x, const torch::Tensor& t,
                                const torch::Tensor&) {
    return torch::tanh(torch::matmul(x, weight) + t.to(torch::kFloat).view({-1, 1, 1, 1}) / 100);
  };
  const auto x_T = torch::randn({2, 3, 4, 3});
  SampleOptions options;
  options.steps = 10;
  torch::manual_seed(10);
  const auto a = sample(diffusion, denoise, x_T, {}, options);
  torch::manual_seed(11);
  const auto b = sample(diffusion, denoise, x_T, {}, options);
  CHECK(torch::equal(a, b));
  options.eta = 1.0;
  torch::manual_seed(10);
  const auto c = sample(diffusion, denoise, x_T, {}, options);
  torch::manual_seed(11);
  const auto d = sample(diffusion, denoise, x_T, {}, options);
  CHECK(max_abs(c, d) > 1e-3);
}

TEST_CASE("an eps denoiser that is off does not blow the motion up: x0 is clipped", "[diffusion]") {
  // At T = 1000 (cosine) the first DDIM step divides by sqrt(alpha_bar) ~ 1e-3: an eps that is
  // 0.5 off would put the motion hundreds of units away without the clip.
  const GaussianDiffusion diffusion(make_config(Schedule::cosine, 1000));
  const DenoiseFn off = [](const torch::Tensor& x, const torch::Tensor&, const torch::Tensor&) {
    return x * 0.5;
  };
  const auto x_T = torch::randn({2, 5, 4, 3}, torch::Generator(at::detail::createCPUGenerator(3)));
  for (const Sampler sampler : {Sampler::ddim, Sampler::ddpm}) {
    SampleOptions options;
    options.sampler = sampler;
    options.steps = 10;
    const auto x = sample(diffusion, off, x_T, {}, options);
    CHECK(x.isfinite().all().item<bool>());
    CHECK(x.abs().max().item<double>() <= 4.0 + 1e-5);
  }
}

TEST_CASE("guidance mixes the conditional and unconditional outputs", "[diffusion]") {
  DiffusionConfig config = make_config(Schedule::cosine, 10);
  config.objective = Objective::regression;  // one call: the output is the sample
  const GaussianDiffusion diffusion(config);
  std::vector<bool> dropped;
  const DenoiseFn denoise = [&](const torch::Tensor& x, const torch::Tensor& t,
                                const torch::Tensor& drop) {
    CHECK((t == 9).all().item<bool>());
    dropped.push_back(drop.defined() && drop.all().item<bool>());
    const double value = dropped.back() ? 1.0 : 3.0;
    return torch::full_like(x, value);
  };
  const auto x_T = torch::randn({2, 3, 4, 3});
  SampleOptions options;
  options.guidance = 2.5;
  const auto x = sample(diffusion, denoise, x_T, {}, options);
  CHECK(dropped == std::vector<bool>{false, true});
  CHECK(max_abs(x, torch::full_like(x, 1.0 + 2.5 * (3.0 - 1.0))) < 1e-6);
}

TEST_CASE("training loss draws timesteps and drops the video at the configured rate",
          "[diffusion]") {
  torch::manual_seed(3);
  DiffusionConfig config = make_config(Schedule::cosine, 50);
  config.cond_dropout = 1.0;
  const GaussianDiffusion always(config);
  const auto x0 = torch::randn({4, 2, 3, 3});
  bool all_dropped = false;
  const DenoiseFn denoise = [&](const torch::Tensor& x, const torch::Tensor& t,
                                const torch::Tensor& drop) {
    CHECK(((t >= 0) & (t < 50)).all().item<bool>());
    all_dropped = drop.defined() && drop.all().item<bool>();
    return torch::zeros_like(x);
  };
  const auto loss = always.loss(denoise, x0, {});
  CHECK(all_dropped);
  CHECK(loss.item<double>() == Approx(1.0).margin(0.5));  // E[eps^2] = 1 for a zero output
  config.cond_dropout = 0.0;
  config.objective = Objective::regression;
  const GaussianDiffusion regression(config);
  const DenoiseFn regress = [&](const torch::Tensor& x, const torch::Tensor& t,
                                const torch::Tensor& drop) {
    CHECK((t == 49).all().item<bool>());
    CHECK_FALSE(drop.defined());
    return torch::zeros_like(x);
  };
  CHECK(regression.loss(regress, x0, {}).item<double>() ==
        Approx(x0.square().mean().item<double>()));
}
