#include <torch/torch.h>

#include <catch2/catch.hpp>

#include "helpers.h"
#include "skelmo/core/error.h"
#include "skelmo/diffusion/gaussian.h"
#include "skelmo/diffusion/sampler.h"
#include "skelmo/fit/tracks.h"
#include "skelmo/model/attention.h"
#include "skelmo/model/batched_matmul.h"
#include "skelmo/model/cost.h"
#include "skelmo/model/denoiser.h"
#include "skelmo/model/dinov2.h"
#include "skelmo/model/injection.h"
#include "skelmo/model/representation.h"
#include "skelmo/model/safetensors.h"
#include "skelmo/model/synthetic.h"
#include "skelmo/model/topology.h"
#include "skelmo/model/video.h"
#include "skelmo/render/framing.h"
#include "skelmo/render/views.h"

using namespace skelmo;
using namespace skelmo::model;
using Catch::Matchers::Contains;
using torch::indexing::Slice;

namespace {

ModelConfig tiny_config() {
  ModelConfig config;
  config.dim = 32;
  config.blocks = 2;
  config.heads = 2;
  config.dropout = 0.0;
  config.temporal_window = 3;
  config.video.patch = 8;
  config.video.layers = 1;
  config.injection.heads = 2;
  return config;
}

double max_abs(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<double>();
}

torch::Tensor run(SkelMoModel& model, const data::ModelInputs& in, const torch::Tensor& x_t,
                  const torch::Tensor& t) {
  const auto condition = model->condition(in);
  return model->forward(x_t, t, in, condition);
}

// Copies `src` into the leading corner of a tensor of `shape` filled with `fill`.
torch::Tensor pad_into(const torch::Tensor& src, torch::Tensor fill) {
  auto corner = fill;
  for (int64_t d = 0; d < src.dim(); ++d) corner = corner.narrow(d, 0, src.size(d));
  corner.copy_(src);  // a view: writes into fill
  return fill;
}

// The same batch with extra padded joints and frames full of garbage.
data::ModelInputs pad(const data::ModelInputs& in, int64_t J2, int64_t L2) {
  const int64_t B = in.rest.size(0), V = in.skin.size(2);
  const int64_t H = in.video.size(3), W = in.video.size(4);
  data::ModelInputs out = in;
  out.rest = pad_into(in.rest, torch::randn({B, J2, 3}) * 5);
  out.joint_mask = pad_into(in.joint_mask, torch::zeros({B, J2}, torch::kBool));
  out.frame_mask = pad_into(in.frame_mask, torch::zeros({B, L2}, torch::kBool));
  out.hops = pad_into(in.hops, torch::randint(0, 9, {B, J2, J2}, torch::kLong));
  out.relations = pad_into(in.relations, torch::randint(0, 6, {B, J2, J2}, torch::kLong));
  out.video = pad_into(in.video, torch::randn({B, L2, 3, H, W}) * 3);
  out.skin = pad_into(in.skin, torch::rand({B, J2, V}));
  return out;
}

}  // namespace

TEST_CASE("batched_matmul is torch::matmul, its gradients and broadcasting too", "[model]") {
  torch::manual_seed(5);
  // [2, 1, 5, 7, 3] x [1, 4, 5, 3, 6]: odd sizes, leading dimensions broadcast both ways.
  const auto a = torch::randn({2, 1, 5, 7, 3}, torch::requires_grad());
  const auto b = torch::randn({1, 4, 5, 3, 6}, torch::requires_grad());
  const auto c = batched_matmul(a, b);
  const auto expected = torch::matmul(a, b);
  REQUIRE(c.sizes() == expected.sizes());
  CHECK(torch::allclose(c, expected, 1e-5, 1e-6));
  const auto weight = torch::randn(c.sizes());
  const auto grads = torch::autograd::grad({(c * weight).sum()}, {a, b});
  const auto expected_grads = torch::autograd::grad({(expected * weight).sum()}, {a, b});
  CHECK(torch::allclose(grads[0], expected_grads[0], 1e-5, 1e-5));
  CHECK(torch::allclose(grads[1], expected_grads[1], 1e-5, 1e-5));
  // Other dtypes take torch::matmul, with the same result.
  const auto a64 = a.detach().to(torch::kDouble), b64 = b.detach().to(torch::kDouble);
  CHECK(torch::equal(batched_matmul(a64, b64), torch::matmul(a64, b64)));
}

TEST_CASE("attention adds the topology terms and gives zeros for fully masked rows", "[model]") {
  torch::manual_seed(0);
  const int64_t B = 2, H = 2, Q = 3, K = 3, C = 4, E = 5;
  const auto q = torch::randn({B, H, Q, C}, torch::requires_grad());
  const auto k = torch::randn({B, H, K, C});
  const auto v = torch::randn({B, H, K, C});
  TopologyTerm topo;
  topo.index = torch::randint(0, E, {B, 1, Q, K}, torch::kLong);
  topo.key_table = torch::randn({E, C});
  topo.query_table = torch::randn({E, C});
  auto mask = torch::ones({B, 1, Q, K}, torch::kBool);
  mask.index_put_({0, 0, 1, 2}, false);
  mask.index_put_({1, 0, 2}, false);  // sample 1, query 2: no key at all
  const auto out = attention(q, k, v, mask, &topo);

  auto expected = torch::zeros({B, H, Q, C});
  {
    torch::NoGradGuard no_grad;
    for (int64_t b = 0; b < B; ++b)
      for (int64_t h = 0; h < H; ++h)
        for (int64_t i = 0; i < Q; ++i) {
          if (b == 1 && i == 2) continue;  // stays zero
          auto logits = torch::full({K}, -1e30);
          for (int64_t j = 0; j < K; ++j) {
            if (!mask[b][0][i][j].item<bool>()) continue;
            const auto e = topo.index[b][0][i][j].item<int64_t>();
            logits[j] = (q[b][h][i].dot(k[b][h][j]) + q[b][h][i].dot(topo.key_table[e]) +
                         topo.query_table[e].dot(k[b][h][j])) /
                        2.0;
          }
          expected[b][h][i] = torch::matmul(torch::softmax(logits, 0), v[b][h]);
        }
  }
  CHECK(max_abs(out.detach(), expected) < 1e-5);
  out.sum().backward();
  CHECK(torch::isfinite(q.grad()).all().item<bool>());
  CHECK_THROWS_WITH(
      attention(q, k.slice(-1, 0, 2), v),
      Contains("attention: q [2, 2, 3, 4], k [2, 2, 3, 2]") || Contains("do not match"));
}

TEST_CASE("the model gives the right shapes for odd sizes in every mode", "[model]") {
  torch::manual_seed(1);
  struct Case {
    int64_t B, L, J;
    FusionMode fusion;
    bool injection;
    TopologyBias bias;
    Representation representation;
  };
  const std::vector<Case> cases = {
      {1, 1, 1, FusionMode::bidirectional, true, TopologyBias::embedding, Representation::global},
      {3, 5, 7, FusionMode::bidirectional, true, TopologyBias::embedding, Representation::global},
      {1, 1, 1, FusionMode::one_way, false, TopologyBias::scalar, Representation::relative},
      {2, 3, 4, FusionMode::none, true, TopologyBias::scalar, Representation::relative}};
  for (const auto& c : cases) {
    ModelConfig config = tiny_config();
    config.fusion.mode = c.fusion;
    config.injection.enabled = c.injection;
    config.topology_bias = c.bias;
    config.representation = c.representation;
    SkelMoModel model(config);
    SyntheticSizes sizes;
    sizes.batch = c.B;
    sizes.frames = c.L;
    sizes.joints = c.J;
    const auto batch = synthetic_batch(sizes);
    const auto condition = model->condition(batch.inputs);
    CHECK(condition.video.sizes() == torch::IntArrayRef({c.B, c.L, 4, 32}));
    if (c.injection) CHECK(condition.joint_features.sizes() == torch::IntArrayRef({c.B, c.J, 32}));
    const auto out =
        model->forward(torch::randn({c.B, c.L, c.J, 3}),
                       torch::randint(0, 1000, {c.B}, torch::kLong), batch.inputs, condition);
    CHECK(out.sizes() == torch::IntArrayRef({c.B, c.L, c.J, 3}));
    CHECK(torch::isfinite(out).all().item<bool>());
  }
}

TEST_CASE("the model refuses inputs of the wrong shape, naming them", "[model]") {
  SkelMoModel model(tiny_config());
  const auto batch = synthetic_batch({});
  const auto condition = model->condition(batch.inputs);
  const auto t = torch::zeros({2}, torch::kLong);
  CHECK_THROWS_WITH(model->forward(torch::zeros({2, 4, 6, 3}), t, batch.inputs, condition),
                    Contains("x_t [2, 4, 6, 3] must be [B, L, J, 3] = [2, 4, 5, 3]"));
  auto bad = batch.inputs;
  bad.hops = bad.hops.slice(2, 0, 3);
  CHECK_THROWS_WITH(model->condition(bad), Contains("hops [2, 5, 3]"));
}

TEST_CASE("padded joints and frames do not change the outputs of real ones", "[model]") {
  const std::vector<std::pair<FusionMode, Representation>> modes = {
      {FusionMode::bidirectional, Representation::global},
      {FusionMode::one_way, Representation::global},
      {FusionMode::none, Representation::global},
      {FusionMode::bidirectional, Representation::relative},
      {FusionMode::bidirectional, Representation::rest_offset}};
  for (const auto& [fusion, representation] : modes) {
    torch::manual_seed(2);
    ModelConfig config = tiny_config();
    config.fusion.mode = fusion;
    config.representation = representation;
    SkelMoModel model(config);
    model->eval();
    SyntheticSizes sizes;
    sizes.frames = 5;
    sizes.joints = 4;
    const auto batch = synthetic_batch(sizes);
    const auto x_t = torch::randn({2, 5, 4, 3});
    const auto t = torch::tensor({3, 700}, torch::kLong);
    const auto out = run(model, batch.inputs, x_t, t);
    const auto padded = pad(batch.inputs, 7, 9);
    const auto x_padded = pad_into(x_t, torch::randn({2, 9, 7, 3}) * 4);
    const auto out_padded = run(model, padded, x_padded, t);
    INFO("fusion " << int(fusion) << " representation " << int(representation));
    CHECK(max_abs(out_padded.index({Slice(), Slice(0, 5), Slice(0, 4)}), out) < 1e-5);
    CHECK(out_padded.index({Slice(), Slice(5)}).abs().max().item<double>() == 0.0);
    CHECK(out_padded.index({Slice(), Slice(), Slice(4)}).abs().max().item<double>() == 0.0);
  }
}

TEST_CASE("permuting joints with their topology, skin and rest pose permutes the outputs",
          "[model]") {
  torch::manual_seed(3);
  SkelMoModel model(tiny_config());
  model->eval();
  SyntheticSizes sizes;
  sizes.joints = 6;
  const auto batch = synthetic_batch(sizes);
  const auto x_t = torch::randn({2, 4, 6, 3});
  const auto t = torch::tensor({10, 500}, torch::kLong);
  const auto out = run(model, batch.inputs, x_t, t);
  const auto perm = torch::tensor({4, 2, 0, 5, 1, 3}, torch::kLong);
  auto permuted = batch.inputs;
  permuted.rest = batch.inputs.rest.index_select(1, perm);
  permuted.joint_mask = batch.inputs.joint_mask.index_select(1, perm);
  permuted.hops = batch.inputs.hops.index_select(1, perm).index_select(2, perm);
  permuted.relations = batch.inputs.relations.index_select(1, perm).index_select(2, perm);
  permuted.skin = batch.inputs.skin.index_select(1, perm);
  const auto out_permuted = run(model, permuted, x_t.index_select(2, perm), t);
  CHECK(max_abs(out_permuted, out.index_select(2, perm)) < 1e-5);
  // A different topology with the same joints does change the output (the terms are used).
  auto other = batch.inputs;
  other.hops = batch.inputs.hops.flip({0});
  other.relations = batch.inputs.relations.flip({0});
  CHECK(max_abs(run(model, other, x_t, t), out) > 1e-4);
}

TEST_CASE("the injection mask lets joints see only joints they share skin with", "[model]") {
  // Vertex 0: joints 0 and 1; vertex 1: joint 1; vertex 2: joint 2 and padded joint 4;
  // joint 3 has no skin.
  auto skin = torch::zeros({1, 5, 3});
  skin.index_put_({0, 0, 0}, 0.5);
  skin.index_put_({0, 1, 0}, 0.5);
  skin.index_put_({0, 1, 1}, 1.0);
  skin.index_put_({0, 2, 2}, 0.6);
  skin.index_put_({0, 4, 2}, 0.4);
  const auto joint_mask = torch::tensor({true, true, true, true, false}).view({1, 5});
  const auto mask = injection_mask(skin, joint_mask, true)[0];
  const auto expected =
      torch::tensor({{1, 1, 0, 0, 0}, {1, 1, 0, 0, 0}, {0, 0, 1, 0, 0}, {0, 0, 0, 1, 0}},
                    torch::kLong)
          .to(torch::kBool);
  CHECK(torch::equal(mask.slice(0, 0, 4), expected));
  const auto open = injection_mask(skin, joint_mask, false)[0];
  CHECK(torch::equal(open.slice(0, 0, 4), joint_mask.expand({4, 5})));

  // Eq. 1-3 by hand: one view whose feature map is constant per channel region.
  const auto maps = torch::arange(2 * 4, torch::kFloat).view({1, 1, 2, 2, 2});  // [B,N,C,h,w]
  // Vertex v sits at the centre of cell (row 0, col v % 2).
  const auto projections =
      torch::tensor({{-0.5, -0.5}, {0.5, -0.5}, {-0.5, -0.5}}).view({1, 1, 3, 2});
  const auto visible = torch::tensor({true, true, false}).view({1, 1, 3});
  const auto texture = joint_texture_features(maps, projections, visible, skin);
  // f_v0 = (0, 4), f_v1 = (1, 5), f_v2 = 0 (not visible).
  CHECK(max_abs(texture.features[0][0], torch::tensor({0.0f, 4.0f})) < 1e-6);
  CHECK(max_abs(texture.features[0][1], torch::tensor({1.0f / 1.5f, (0.5f * 4 + 5) / 1.5f})) <
        1e-5);
  CHECK(torch::equal(texture.skinned[0], torch::tensor({true, true, true, false, true})));
}

TEST_CASE("injection reaches a joint only from the joints its mask allows", "[model]") {
  torch::manual_seed(4);
  SkelMoModel model(tiny_config());
  model->eval();
  auto batch = synthetic_batch({});
  // Sample 0: joints 0-1 share vertices, 2-3 share vertices, joint 4 has none.
  auto skin = torch::zeros({2, 5, 32});
  skin.index_put_({Slice(), 0, Slice(0, 10)}, 1.0);
  skin.index_put_({Slice(), 1, Slice(5, 12)}, 1.0);
  skin.index_put_({Slice(), 2, Slice(12, 20)}, 1.0);
  skin.index_put_({Slice(), 3, Slice(18, 32)}, 1.0);
  batch.inputs.skin = skin;
  const auto condition = model->condition(batch.inputs);
  CHECK(torch::equal(condition.joint_features[0][4], model->unskinned.detach()));
  const auto ctx = model->context(batch.inputs, condition, 4);
  const auto h = torch::randn({2, 5, 5, 32});
  auto block = model->blocks[0]->as<DenoiserBlockImpl>();
  const auto before = block->injection_update(h, ctx);
  auto changed = ctx;
  changed.joint_features = condition.joint_features.clone();
  changed.joint_features.index_put_({Slice(), 2}, torch::randn({2, 32}));
  const auto after = block->injection_update(h, changed);
  const auto diff = (after - before).abs().amax({0, 1, 3});  // per joint [J]
  CHECK(diff[0].item<double>() == 0.0);
  CHECK(diff[1].item<double>() == 0.0);
  CHECK(diff[4].item<double>() == 0.0);
  CHECK(diff[2].item<double>() > 1e-4);
  CHECK(diff[3].item<double>() > 1e-4);
}

TEST_CASE("gradients reach every trainable parameter", "[model]") {
  for (FusionMode fusion : {FusionMode::bidirectional, FusionMode::one_way, FusionMode::none}) {
    torch::manual_seed(5);
    ModelConfig config = tiny_config();
    config.blocks = 1;
    config.fusion.mode = fusion;
    config.topology_bias =
        fusion == FusionMode::one_way ? TopologyBias::scalar : TopologyBias::embedding;
    SkelMoModel model(config);
    auto batch = synthetic_batch({});
    batch.inputs.skin.index_put_({0, 1}, 0.0);  // an unskinned joint
    const auto condition = model->condition(batch.inputs);
    const auto out = model->forward(torch::randn({2, 4, 5, 3}), torch::tensor({5, 300}),
                                    batch.inputs, condition, torch::tensor({true, false}));
    out.square().sum().backward();
    for (const auto& p : model->named_parameters()) {
      INFO("fusion " << int(fusion) << " parameter " << p.key());
      REQUIRE(p.value().grad().defined());
      CHECK(p.value().grad().abs().sum().item<double>() > 0.0);
    }
  }
}

TEST_CASE("relative offsets and global positions convert both ways", "[model]") {
  // 0 is the root, 1 and 3 its children, 2 the child of 1.
  const std::vector<int64_t> tree = {-1, 0, 1, 0};
  const auto [hops, relations] = tree_topology(tree);
  CHECK(hops[2][3].item<int64_t>() == 3);
  CHECK(relations[1][0].item<int64_t>() == kRelationParent);
  CHECK(relations[0][1].item<int64_t>() == kRelationChild);
  CHECK(relations[1][3].item<int64_t>() == kRelationSibling);
  CHECK(relations[2][2].item<int64_t>() == kRelationEndEffector);
  const auto joint_mask = torch::ones({1, 4}, torch::kBool);
  const auto parents = parents_from_relations(relations.unsqueeze(0), joint_mask);
  CHECK(torch::equal(parents[0], torch::tensor(tree)));
  const auto global =
      torch::tensor(
          {{1.0f, 0.0f, 0.0f}, {1.0f, 1.0f, 0.0f}, {1.0f, 1.0f, 2.0f}, {0.0f, 0.0f, 3.0f}})
          .view({1, 1, 4, 3});
  const auto relative = to_relative(global, parents);
  const auto expected =
      torch::tensor(
          {{1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, {0.0f, 0.0f, 2.0f}, {-1.0f, 0.0f, 3.0f}})
          .view({1, 1, 4, 3});
  CHECK(max_abs(relative, expected) < 1e-6);
  CHECK(max_abs(to_global(relative, parents), global) < 1e-6);
  const auto motion = torch::randn({1, 5, 4, 3});
  CHECK(max_abs(to_global(to_relative(motion, parents), parents), motion) < 1e-5);
  // The offset representation is the motion minus the rest pose: the rest pose held is zero.
  const auto rest = global.view({1, 4, 3});
  CHECK(max_abs(to_representation(Representation::rest_offset, global, parents, rest),
                torch::zeros_like(global)) < 1e-7);
  CHECK(max_abs(from_representation(
                    Representation::rest_offset,
                    to_representation(Representation::rest_offset, motion, parents, rest), parents,
                    rest),
                motion) < 1e-6);
}

TEST_CASE("the search_offset representation: the rest pose moved by each frame's root is zero",
          "[model]") {
  torch::manual_seed(5);
  // Per frame a turn about +Y and a move, and one frame of a turn about another axis.
  const int64_t B = 2, L = 3, J = 4;
  auto roots = torch::zeros({B, L, 3, 4});
  for (int64_t b = 0; b < B; ++b)
    for (int64_t l = 0; l < L; ++l) {
      const double h = 0.4 * double(b + 1) * double(l);
      roots[b][l] = torch::tensor({{std::cos(h), 0.0, std::sin(h), 0.1 * double(l)},
                                   {0.0, 1.0, 0.0, -0.2},
                                   {-std::sin(h), 0.0, std::cos(h), 0.3 * double(b)}})
                        .to(torch::kFloat);
    }
  roots[1][2] = torch::tensor(
      {{1.0f, 0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -1.0f, 0.5f}, {0.0f, 1.0f, 0.0f, 0.0f}});
  const auto rest = torch::randn({B, J, 3});
  auto joint_mask = torch::ones({B, J}, torch::kBool);
  joint_mask[1][3] = false;
  const auto moved = moved_rest(roots, rest, joint_mask);
  REQUIRE(moved.sizes() == torch::IntArrayRef({B, L, J, 3}));
  for (int64_t b = 0; b < B; ++b)
    for (int64_t l = 0; l < L; ++l)
      for (int64_t j = 0; j < J; ++j) {
        const auto expected =
            b == 1 && j == 3
                ? torch::zeros({3})
                : torch::matmul(roots[b][l].slice(1, 0, 3), rest[b][j]) + roots[b][l].select(1, 3);
        CHECK(max_abs(moved[b][l][j], expected) < 1e-6);
      }
  CHECK(max_abs(moved_rest(torch::eye(3, 4).expand({B, L, 3, 4}), rest, joint_mask),
                rest.unsqueeze(1).expand({B, L, J, 3}) *
                    joint_mask.view({B, 1, J, 1}).to(torch::kFloat)) < 1e-7);

  // The model's origin: the rest pose moved by the window's roots when searched, else the rest.
  ModelConfig config = tiny_config();
  config.representation = Representation::search_offset;
  SkelMoModel model(config);
  model->eval();
  auto in = synthetic_batch({}).inputs;  // [2, 4 frames, 5 joints]
  const int64_t Ls = in.frame_mask.size(1), Js = in.rest.size(1);
  const auto zero = torch::zeros({B, Ls, Js, 3});
  const auto at_rest = in.rest.unsqueeze(1).expand({B, Ls, Js, 3});
  CHECK(max_abs(model->decode_motion(zero, model->condition(in)), at_rest) < 1e-7);
  in.roots = torch::eye(3, 4).repeat({B, Ls, 1, 1});
  in.roots.select(-1, 3).select(-1, 0).fill_(0.25f);  // moved +x by 0.25
  const auto cond = model->condition(in);
  CHECK(max_abs(cond.origin, moved_rest(in.roots, in.rest, in.joint_mask)) < 1e-7);
  const auto truth = torch::randn({B, Ls, Js, 3});
  CHECK(max_abs(model->encode_motion(truth, cond), truth - cond.origin) < 1e-6);
  CHECK(max_abs(model->decode_motion(model->encode_motion(truth, cond), cond), truth) < 1e-6);
  in.roots = torch::zeros({B, Ls + 1, 3, 4});
  CHECK_THROWS_WITH(model->condition(in), Contains("roots"));
  // The offset representation keeps the rest pose whatever roots come with the batch.
  config.representation = Representation::rest_offset;
  SkelMoModel offset(config);
  in.roots = torch::eye(3, 4).repeat({B, Ls, 1, 1}) * 2;
  const auto offset_cond = offset->condition(in);
  CHECK_FALSE(offset_cond.origin.defined());
  CHECK(max_abs(offset->decode_motion(zero, offset_cond), at_rest) < 1e-7);
}

TEST_CASE("a tiny model overfits one batch", "[model]") {
  torch::manual_seed(6);
  ModelConfig config = tiny_config();
  config.blocks = 1;
  SkelMoModel model(config);
  DiffusionConfig dconfig;
  dconfig.steps = 100;
  const diffusion::GaussianDiffusion diffusion(dconfig);
  const auto batch = synthetic_batch({});
  const auto t = torch::tensor({10, 60}, torch::kLong);
  const auto noise = torch::randn_like(batch.motion);
  const auto mask = SkelMoModelImpl::motion_mask(batch.inputs);
  torch::optim::Adam optimizer(model->parameters(), torch::optim::AdamOptions(3e-3));
  double first = 0.0, last = 0.0;
  for (int step = 0; step < 300; ++step) {
    const auto condition = model->condition(batch.inputs);
    const diffusion::DenoiseFn denoise = [&](const torch::Tensor& x, const torch::Tensor& tt,
                                             const torch::Tensor& drop) {
      return model->forward(x, tt, batch.inputs, condition, drop);
    };
    const auto x0 = model->encode_motion(batch.motion, condition);
    const auto loss = diffusion.loss(denoise, x0, mask, t, noise, {});
    optimizer.zero_grad();
    loss.backward();
    optimizer.step();
    last = loss.item<double>();
    if (step == 0) first = last;
    if (last < 0.05 * first) break;
  }
  INFO("loss " << first << " -> " << last);
  CHECK(last < 0.1 * first);
}

TEST_CASE("DINOv2 loads weights written by the conversion format and refuses wrong shapes",
          "[model]") {
  skelmo::test::TempDir dir;
  const auto small = DinoV2Options().dim(32).depth(2).heads(2).position_grid(4);
  torch::manual_seed(7);
  DinoV2 source(small);
  const auto file = dir.path("vit.safetensors");
  source->save(file);
  torch::manual_seed(8);
  DinoV2 loaded(small);
  const auto images = torch::rand({2, 3, 28, 28});  // a 2 x 2 grid: interpolated positions
  CHECK(max_abs(loaded->forward(images), source->forward(images)) > 1e-3);
  loaded->load(file, /*freeze=*/true);
  CHECK(loaded->frozen());
  for (const auto& p : loaded->parameters()) CHECK_FALSE(p.requires_grad());
  const auto out = loaded->forward(images);
  CHECK(out.sizes() == torch::IntArrayRef({2, 4, 32}));
  CHECK(max_abs(out, source->forward(images)) == 0.0);
  const auto full = torch::rand({1, 3, 56, 56});  // the stored 4 x 4 grid
  CHECK(max_abs(loaded->forward(full), source->forward(full)) == 0.0);

  // A ViT with another MLP width: the first tensor that differs is named with both shapes.
  DinoV2 wider(DinoV2Options(small).mlp_ratio(2.0));
  wider->save(dir.path("wider.safetensors"));
  CHECK_THROWS_AS(loaded->load(dir.path("wider.safetensors"), true), InputError);
  CHECK_THROWS_WITH(
      loaded->load(dir.path("wider.safetensors"), true),
      Contains("tensor 'blocks.0.mlp.fc1.weight' has shape [64, 32], expected [128, 32]"));
  auto tensors = read_safetensors(file);
  tensors.erase("norm.bias");
  write_safetensors(dir.path("missing.safetensors"), tensors);
  CHECK_THROWS_WITH(loaded->load(dir.path("missing.safetensors"), true),
                    Contains("tensor 'norm.bias' is missing"));
  tensors["norm.bias"] = torch::zeros({32});
  tensors["mask_token"] = torch::zeros({1, 32});
  write_safetensors(dir.path("extra.safetensors"), tensors);
  CHECK_THROWS_WITH(loaded->load(dir.path("extra.safetensors"), true),
                    Contains("tensor 'mask_token' [1, 32] is not a parameter"));
  dir.write("short.safetensors", std::string("\x10\0\0\0\0\0\0\0{}", 10));
  CHECK_THROWS_WITH(read_safetensors(dir.path("short.safetensors")),
                    Contains("runs past the end of the file"));
}

TEST_CASE("safetensors round-trips every dtype it stores", "[model]") {
  skelmo::test::TempDir dir;
  std::map<std::string, torch::Tensor> tensors = {{"a", torch::randn({2, 3})},
                                                  {"b", torch::randint(0, 100, {4}, torch::kLong)},
                                                  {"c", torch::rand({3}) > 0.5},
                                                  {"d", torch::randn({1, 2, 1}, torch::kDouble)},
                                                  {"e", torch::zeros({0, 3})}};
  write_safetensors(dir.path("t.safetensors"), tensors);
  const auto back = read_safetensors(dir.path("t.safetensors"));
  REQUIRE(back.size() == tensors.size());
  for (const auto& [name, tensor] : tensors) {
    INFO(name);
    CHECK(back.at(name).scalar_type() == tensor.scalar_type());
    CHECK(torch::equal(back.at(name), tensor));
  }
}

TEST_CASE("the model runs with a DINOv2 backbone and reports its cost", "[model]") {
  torch::manual_seed(9);
  ModelConfig config = tiny_config();
  config.blocks = 1;
  config.video.backbone = Backbone::dinov2;
  CHECK_THROWS_WITH(SkelMoModel(config), Contains("model.video.patch: 8"));
  config.video.patch = 14;
  SkelMoModel model(config);
  SyntheticSizes sizes;
  sizes.batch = 1;
  sizes.frames = 2;
  sizes.image = 28;
  sizes.view_size = 28;
  const auto batch = synthetic_batch(sizes);
  const auto condition = model->condition(batch.inputs);
  CHECK(condition.video.sizes() == torch::IntArrayRef({1, 2, 4, 32}));
  const auto out =
      model->forward(torch::randn({1, 2, 5, 3}), torch::tensor({3}), batch.inputs, condition);
  CHECK(out.sizes() == torch::IntArrayRef({1, 2, 5, 3}));
  // A 384-wide, 12-block ViT-S dominates the parameters.
  CHECK(count_parameters(*model).total > 21'000'000);
  CostDims dims;
  dims.image = dims.view_size = 28;
  const auto cost = forward_flops(*model, dims);
  CHECK(cost.part("video_backbone") > cost.part("mlp"));
}

TEST_CASE("parameter count and FLOPs per forward follow the model's size", "[model]") {
  Config config;
  config.model = tiny_config();
  config.data.frames = 8;
  config.data.image_size = 32;
  const auto small = describe_model(config);
  CHECK(small.parameters > 0);
  CHECK(small.trainable == small.parameters);
  config.model.blocks = 4;
  const auto deeper = describe_model(config);
  CHECK(deeper.parameters > small.parameters);
  const auto part = [](const ModelSummary& s, const char* name) { return s.cost.part(name); };
  CHECK(part(deeper, "skeletal_attention") == Approx(2 * part(small, "skeletal_attention")));
  CHECK(part(deeper, "video_backbone") == Approx(part(small, "video_backbone")));
  // Per-block MLP FLOPs by hand: 2 linears of B (L+1) J tokens, C -> 4C -> C, + video MLP.
  const double B = 16, T = 9, J = 24, C = 32, P = 16, L = 8;
  CHECK(part(small, "mlp") ==
        Approx(2 * (2 * 2 * B * T * J * C * 4 * C + 2 * 2 * B * L * P * C * 4 * C)));
}

TEST_CASE("the one-step regression mode learns motion that only the video carries", "[model]") {
  // Two samples with the same skeleton, rest pose and views but different videos and motions:
  // the loss can only fall below the spread between them if the video pathway carries signal.
  torch::manual_seed(10);
  ModelConfig config = tiny_config();
  config.blocks = 1;
  SkelMoModel model(config);
  DiffusionConfig dconfig;
  dconfig.steps = 100;
  dconfig.objective = Objective::regression;
  const diffusion::GaussianDiffusion diffusion(dconfig);
  auto batch = synthetic_batch({});
  auto& in = batch.inputs;
  for (auto* t :
       {&in.rest, &in.hops, &in.relations, &in.views, &in.projections, &in.visibility, &in.skin})
    *t = t->slice(0, 0, 1).expand_as(*t).clone();
  in.video.index_put_({0}, 0.1);
  in.video.index_put_({1}, 0.9);
  const auto offset = torch::tensor({-0.3f, 0.3f}).view({2, 1, 1, 1});
  const auto motion = in.rest.unsqueeze(1).expand({2, 4, 5, 3}) + offset;
  const auto mask = SkelMoModelImpl::motion_mask(in);
  const double spread = 0.3 * 0.3;  // the loss of the best video-blind prediction
  torch::optim::Adam optimizer(model->parameters(), torch::optim::AdamOptions(3e-3));
  double loss_value = 0.0;
  for (int step = 0; step < 300; ++step) {
    const auto condition = model->condition(in);
    const diffusion::DenoiseFn denoise = [&](const torch::Tensor& x, const torch::Tensor& t,
                                             const torch::Tensor& drop) {
      return model->forward(x, t, in, condition, drop);
    };
    const auto t = torch::full({2}, 99, torch::kLong);
    // Fresh noise every step, so the input noise cannot tell the samples apart.
    const auto loss = diffusion.loss(denoise, motion, mask, t, torch::randn_like(motion), {});
    optimizer.zero_grad();
    loss.backward();
    optimizer.step();
    loss_value = loss.item<double>();
    if (loss_value < 0.02 * spread) break;
  }
  INFO("loss " << loss_value << ", video-blind floor " << spread);
  CHECK(loss_value < 0.1 * spread);
}

TEST_CASE("dropout zeroes a fraction p in training, rescales the rest, and is off in eval",
          "[model]") {
  torch::manual_seed(11);
  const auto x = torch::ones({400, 400});
  const auto y = inverted_dropout(x, 0.3, /*training=*/true);
  const double zeros = (y == 0).to(torch::kFloat).mean().item<double>();
  CHECK(zeros == Approx(0.3).margin(0.02));
  CHECK(y.mean().item<double>() == Approx(1.0).margin(0.03));
  CHECK(max_abs(y.masked_select(y != 0), torch::full({1}, 1.0 / 0.7)) < 1e-6);
  CHECK(torch::equal(inverted_dropout(x, 0.3, /*training=*/false), x));
  // Each call draws a new mask; the seed repeats them, at any thread count.
  const auto again = inverted_dropout(x, 0.3, /*training=*/true);
  CHECK((again == 0).logical_xor(y == 0).to(torch::kFloat).mean().item<double>() ==
        Approx(2 * 0.3 * 0.7).margin(0.02));
  const int threads = torch::get_num_threads();
  torch::set_num_threads(1);
  torch::manual_seed(11);
  const auto repeated = inverted_dropout(x, 0.3, /*training=*/true);
  torch::set_num_threads(threads);
  CHECK(torch::equal(repeated, y));
  // Neighbouring values are independent: the mask's rows are not shifted copies of each other.
  const auto kept = (y != 0).to(torch::kFloat);
  const auto both = (kept.slice(1, 1) * kept.slice(1, 0, -1)).mean().item<double>();
  CHECK(both == Approx(0.7 * 0.7).margin(0.02));
}

TEST_CASE("sampling reuses one condition, keeps padding at zero and is deterministic with DDIM",
          "[model]") {
  torch::manual_seed(12);
  SkelMoModel model(tiny_config());
  model->eval();
  DiffusionConfig dconfig;
  dconfig.steps = 50;
  const diffusion::GaussianDiffusion diffusion(dconfig);
  auto batch = synthetic_batch({});
  batch.inputs.joint_mask.index_put_({1, 4}, false);
  batch.inputs.frame_mask.index_put_({0, 3}, false);
  const auto condition = model->condition(batch.inputs);
  int calls = 0;
  const diffusion::DenoiseFn denoise = [&](const torch::Tensor& x, const torch::Tensor& t,
                                           const torch::Tensor& drop) {
    ++calls;
    return model->forward(x, t, batch.inputs, condition, drop);
  };
  diffusion::SampleOptions options;
  options.steps = 4;
  options.guidance = 2.0;
  const auto mask = SkelMoModelImpl::motion_mask(batch.inputs);
  const auto x_T = torch::randn({2, 4, 5, 3});
  const auto a = diffusion::sample(diffusion, denoise, x_T, mask, options);
  CHECK(calls == 8);  // two calls (with and without the video) per step
  const auto b = diffusion::sample(diffusion, denoise, x_T, mask, options);
  CHECK(torch::equal(a, b));
  CHECK(torch::isfinite(a).all().item<bool>());
  CHECK(a.index({1, Slice(), 4}).abs().max().item<double>() == 0.0);
  CHECK(a.index({0, 3}).abs().max().item<double>() == 0.0);
  const auto global = model->decode_motion(a, condition);
  CHECK(torch::equal(global, a));  // the global representation is the identity
}

TEST_CASE("the video pathway: a model learns a motion that only its video shows", "[model]") {
  // Each sample moves every joint by +-0.1 in x, and only its video says which way: bright for
  // +, dark for -. The rest pose, topology and views are random and say nothing. Trained as a
  // one-step regression from noise (t = T - 1), the model must read the video to get it right,
  // and a video of the other sign must send it the other way.
  torch::manual_seed(7);
  ModelConfig config = tiny_config();
  config.representation = Representation::rest_offset;
  SkelMoModel model(config);
  torch::optim::AdamW optimizer(model->parameters(), torch::optim::AdamWOptions(3e-3));
  const SyntheticSizes sizes{8, 4, 5, 16, 2, 16, 32};
  const auto make = [&](const torch::Tensor& sign) {  // sign [B] of +-1
    auto b = synthetic_batch(sizes);
    const auto B = sign.size(0);
    b.inputs.video = (0.5 + 0.3 * sign.view({B, 1, 1, 1, 1})).expand_as(b.inputs.video) +
                     0.05 * torch::randn_like(b.inputs.video);
    auto shift = torch::zeros_like(b.motion);
    shift.select(-1, 0).copy_((0.1 * sign).view({B, 1, 1}).expand({B, sizes.frames, sizes.joints}));
    b.motion = b.inputs.rest.unsqueeze(1) + shift;
    return b;
  };
  const auto t = torch::full({sizes.batch}, 999, torch::kLong);
  const auto predict = [&](const SyntheticBatch& b, const data::ModelInputs& in) {
    const auto cond = model->condition(in);
    return model->decode_motion(model->forward(torch::randn_like(b.motion), t, in, cond), cond);
  };
  for (int step = 0; step < 150; ++step) {
    const auto sign = torch::randint(0, 2, {sizes.batch}).to(torch::kFloat) * 2 - 1;
    const auto b = make(sign);
    const auto loss = (predict(b, b.inputs) - b.motion).pow(2).mean();
    optimizer.zero_grad();
    loss.backward();
    optimizer.step();
  }
  model->eval();
  torch::NoGradGuard no_grad;
  const auto sign = torch::tensor({1.f, -1.f, 1.f, -1.f, 1.f, -1.f, 1.f, -1.f});
  const auto b = make(sign);
  auto flipped = b.inputs;
  flipped.video = make(-sign).inputs.video;
  const double error = (predict(b, b.inputs) - b.motion).norm(2, -1).mean().item<double>();
  const double swapped = (predict(b, flipped) - b.motion).norm(2, -1).mean().item<double>();
  INFO("error " << error << " with the other sign's video " << swapped);
  CHECK(error < 0.03);           // holding the rest pose would be 0.1
  CHECK(swapped > 3.0 * error);  // and it follows the video, not the rest
}

TEST_CASE("joint tokens are placed where the framed front camera sees their joints", "[model]") {
  // Two rigs of different proportions: each joint's grid embedding is nearest to the embedding
  // of the patch the framed camera (render/framing.h, height 0; the second rig's frame set by its
  // depth) sees it in at the origin's depth, and its place bias is highest at that patch. (No
  // joint sits on a patch border: x = 0 is one.)
  const std::vector<std::vector<Eigen::Vector3f>> rigs = {
      {{0.02f, -0.45f, 0.1f}, {0.12f, 0.4f, 0}, {-0.31f, 0.07f, -0.05f}, {0.2f, -0.2f, 0}},
      {{0.05f, 0.02f, 0.3f}, {-0.13f, 0.04f, 0}, {0.09f, -0.07f, -0.4f}, {-0.02f, 0.11f, 0}}};
  const int64_t side = 8, patch = 16, dim = 64, J = 4;
  auto rest = torch::zeros({2, J, 3});
  for (int64_t b = 0; b < 2; ++b)
    for (int64_t j = 0; j < J; ++j)
      for (int64_t k = 0; k < 3; ++k) rest[b][j][k] = rigs[size_t(b)][size_t(j)][int(k)];
  const auto place = fit::joint_grid_place(rest, torch::ones({2, J}), side);      // [2, J, 2]
  const auto joints = place_embedding(place, dim);                                // [2, J, C]
  const auto patches = grid_position_embedding(side, side, dim, rest.options());  // [P, C]
  const auto bias = place_bias(place, side, 1.5);
  for (int64_t b = 0; b < 2; ++b) {
    const auto& rig = rigs[size_t(b)];
    const render::Camera camera =
        render::front_camera(int(side * patch), 2.0f, 0.0f, render::framed_fov_degrees(rig, 2.0f));
    for (int64_t j = 0; j < J; ++j) {
      const Eigen::Vector3f& p = rig[size_t(j)];
      const Eigen::Vector2f u = camera.project({p.x(), p.y(), 0.0f});
      const int64_t seen = int64_t(u.y()) / patch * side + int64_t(u.x()) / patch;
      const int64_t nearest = (patches - joints[b][j]).norm(2, -1).argmin().item<int64_t>();
      CHECK(nearest == seen);
      CHECK(bias[b][j].argmax().item<int64_t>() == seen);  // the locality prior peaks there too
    }
  }
}

TEST_CASE("a clip's change is each real frame minus their mean, and nothing for a still clip",
          "[model]") {
  // Two clips of 4 frames, the second with its last frame padded.
  auto video = torch::rand({2, 4, 3, 8, 8});
  auto mask = torch::ones({2, 4}, torch::kBool);
  mask[1][3] = false;
  const auto change = video_change(video, mask);
  const auto mean0 = video[0].mean(0), mean1 = video[1].slice(0, 0, 3).mean(0);
  CHECK((change[0][2] - (video[0][2] - mean0)).abs().max().item<float>() < 1e-6f);
  CHECK((change[1][1] - (video[1][1] - mean1)).abs().max().item<float>() < 1e-6f);
  CHECK(change[1][3].abs().max().item<float>() == 0.0f);                     // padded
  CHECK(change[1].slice(0, 0, 3).sum(0).abs().max().item<float>() < 1e-5f);  // sums to zero
  const auto still = video.select(1, 0).unsqueeze(1).expand({2, 4, 3, 8, 8}).contiguous();
  CHECK(video_change(still, mask).abs().max().item<float>() < 1e-6f);
}

TEST_CASE("model.tracks: a still video gives the model without tracks; a moving one moves them",
          "[model]") {
  torch::manual_seed(3);
  ModelConfig config = tiny_config();
  config.injection.enabled = false;
  SkelMoModel plain(config);
  config.tracks = true;
  SkelMoModel tracked(config);
  plain->eval();
  tracked->eval();
  {
    // The same weights; track_in is the one module only the tracked model has (zero at first).
    torch::NoGradGuard no_grad;
    auto from = plain->named_parameters();
    for (auto& p : tracked->named_parameters())
      if (from.contains(p.key()))
        p.value().copy_(from[p.key()]);
      else
        CHECK(p.key().rfind("track_in.", 0) == 0);
  }
  SyntheticSizes sizes;
  sizes.image = 64;  // the tracker's 15 px window stays clear of the rolled-over border
  auto in = synthetic_batch(sizes).inputs;
  in.video = in.video.slice(1, 0, 1).expand_as(in.video).contiguous();  // still
  const auto x_t = torch::randn({sizes.batch, sizes.frames, sizes.joints, 3});
  const auto t = torch::full({sizes.batch}, 10, torch::kLong);
  torch::NoGradGuard no_grad;
  const auto still = tracked->condition(in);
  CHECK(still.tracks.slice(-1, 0, 2).abs().max().item<float>() < 1e-3);
  CHECK(max_abs(run(plain, in, x_t, t), tracked->forward(x_t, t, in, still)) < 1e-5);
  // The whole video shifted 2 px right per frame: every held track moves 2 px = 0.25 patch
  // (8 px patches) per frame, and the outputs change even with track_in still zero (the
  // locality prior follows the tracks).
  auto moving = in;
  moving.video = in.video.clone();
  for (int64_t l = 1; l < sizes.frames; ++l)
    moving.video.select(1, l).copy_(torch::roll(in.video.select(1, 0), {2 * l}, {3}));
  const auto moved = tracked->condition(moving);
  const auto held = moved.tracks.select(-1, 2) > 0;
  CHECK(held.any().item<bool>());
  const auto cols = moved.tracks.select(-1, 1).select(1, sizes.frames - 1);
  const auto expected = 0.25 * double(sizes.frames - 1);
  const auto held_last = held.select(1, sizes.frames - 1);
  CHECK(((cols - expected).abs() < 0.1).logical_or(~held_last).all().item<bool>());
  CHECK(max_abs(tracked->forward(x_t, t, moving, moved), tracked->forward(x_t, t, moving, still)) >
        1e-6);
  // Dropping the video drops the tracks too.
  const auto drop = torch::ones({sizes.batch}, torch::kBool);
  CHECK(max_abs(tracked->forward(x_t, t, moving, moved, drop),
                tracked->forward(x_t, t, in, still, drop)) < 1e-5);
  // Dropping the patches alone (diffusion.patch_dropout) keeps the tracks: the output is the
  // same whatever the video tokens, and not the output without tracks.
  const auto patches = torch::full({sizes.batch}, kDropPatches, torch::kLong);
  auto other_tokens = moved;
  other_tokens.video = still.video;
  CHECK(max_abs(tracked->forward(x_t, t, moving, moved, patches),
                tracked->forward(x_t, t, moving, other_tokens, patches)) < 1e-5);
  CHECK(max_abs(tracked->forward(x_t, t, moving, moved, patches),
                tracked->forward(x_t, t, moving, moved, drop)) > 1e-6);
  CHECK(max_abs(tracked->forward(x_t, t, moving, moved, patches),
                tracked->forward(x_t, t, moving, moved)) > 1e-6);
}

namespace {

// A tiny model with model.tracks and model.heading (no injection), in eval mode, seeded, and a
// synthetic batch of 32 px frames (sizes.image is set), each frame l frame 0 shifted
// `shift` * l px right.
std::pair<SkelMoModel, skelmo::data::ModelInputs> heading_model(uint64_t seed, int64_t shift,
                                                                SyntheticSizes& sizes) {
  torch::manual_seed(seed);
  ModelConfig config = tiny_config();
  config.injection.enabled = false;
  config.tracks = config.heading = true;
  SkelMoModel model(config);
  model->eval();
  sizes.image = 32;
  auto in = synthetic_batch(sizes).inputs;
  for (int64_t l = 1; l < sizes.frames; ++l)
    in.video.select(1, l).copy_(torch::roll(in.video.select(1, 0), {shift * l}, {3}));
  return {model, in};
}

}  // namespace

TEST_CASE("a start heading: the tracks start at the rest turned so, the heading cue adds it",
          "[model]") {
  SyntheticSizes sizes;
  auto [model, in] = heading_model(5, 0, sizes);  // a still video: the tracks' own turn is 0
  torch::NoGradGuard no_grad;
  const auto facing = model->condition(in);
  // Facing the camera, said or not: the same condition.
  in.start_heading = torch::zeros({sizes.batch});
  const auto zero = model->condition(in);
  CHECK(torch::equal(zero.place, facing.place));
  CHECK(torch::equal(zero.tracks, facing.tracks));
  CHECK(torch::equal(zero.heading, facing.heading));
  // Turned by 0.8 rad in frame 0: places of the turned rest, and the turned rest in every frame.
  in.start_heading = torch::full({sizes.batch}, 0.8f);
  const auto turned = model->condition(in);
  const auto first = fit::start_rest(in.rest, in.start_heading, in.joint_mask);
  CHECK(max_abs(first, in.rest) > 1e-3);
  const auto side = int64_t(std::lround(std::sqrt(double(turned.video.size(2)))));  // patches
  CHECK(torch::allclose(turned.place, fit::joint_grid_place(first, in.joint_mask, side)));
  const auto frames = in.frame_mask.to(torch::kFloat).view({sizes.batch, -1, 1, 1});
  const auto expected =
      fit::turned_rest_offsets(in.rest, torch::full({sizes.batch, sizes.frames}, 0.8f),
                               in.joint_mask) *
      frames;
  CHECK(max_abs(turned.heading, expected) < 1e-4);
}

TEST_CASE("model.heading joins the frame tokens and goes with the video, not with the patches",
          "[model]") {
  SyntheticSizes sizes;
  auto [model, in] = heading_model(4, 2, sizes);  // the video shifted 2 px right per frame
  torch::NoGradGuard no_grad;
  const auto cond = model->condition(in);
  REQUIRE(cond.heading.sizes() == torch::IntArrayRef({sizes.batch, sizes.frames, sizes.joints, 3}));
  const auto x_t = torch::randn({sizes.batch, sizes.frames, sizes.joints, 3});
  const auto t = torch::full({sizes.batch}, 10, torch::kLong);
  // heading_in starts at zero: the heading changes nothing until it is learned.
  auto turned = cond;
  turned.heading = cond.heading + 0.3;
  CHECK(max_abs(model->forward(x_t, t, in, cond), model->forward(x_t, t, in, turned)) < 1e-6);
  model->heading_in->weight.normal_();
  CHECK(max_abs(model->forward(x_t, t, in, cond), model->forward(x_t, t, in, turned)) > 1e-4);
  const auto code = [&](int64_t c) { return torch::full({sizes.batch}, c, torch::kLong); };
  CHECK(model->without_video(turned, code(kDropVideo)).heading.abs().max().item<float>() == 0.0f);
  CHECK(torch::equal(model->without_video(turned, code(kDropPatches)).heading, turned.heading));
}
