#include <torch/torch.h>

#include <catch2/catch.hpp>

#include "skelmo/model/dinov2.h"

using namespace skelmo::model;
namespace F = torch::nn::functional;

namespace {

// A DINOv2 whose pos_embed is [1, 1 + M^2, C] with CLS position 9 and the patch grid `grid`
// [M, M, C], row-major.
DinoV2 with_positions(const torch::Tensor& grid) {
  const int64_t M = grid.size(0), C = grid.size(2);
  DinoV2 vit(DinoV2Options().dim(C).depth(1).heads(1).position_grid(M));
  torch::NoGradGuard no_grad;
  vit->pos_embed.copy_(torch::cat({torch::full({1, 1, C}, 9.0), grid.reshape({1, M * M, C})}, 1));
  return vit;
}

// The size-based resize the code used before: grid [M, M, C] -> [h, w, C].
torch::Tensor resized_to_size(const torch::Tensor& grid, int64_t h, int64_t w) {
  return F::interpolate(grid.permute({2, 0, 1}).unsqueeze(0), F::InterpolateFuncOptions()
                                                                  .size(std::vector<int64_t>{h, w})
                                                                  .mode(torch::kBicubic)
                                                                  .align_corners(false))[0]
      .permute({1, 2, 0});
}

// Within 1e-5 absolute (Approx alone would also allow a relative 1.2e-5).
Approx near(double expected) {
  return Approx(expected).epsilon(0).margin(1e-5);
}

}  // namespace

// Expected values from the official interpolation (facebookresearch/dinov2, vision_transformer.py,
// interpolate_pos_encoding), PyTorch 1.13 (Debian python3-torch, /usr/bin/python3):
//   grid = torch.tensor([0., 1, 2, -1, ...]).reshape(M, M, C)   # a or b below
//   x = grid.permute(2, 0, 1)[None].float()
//   y = torch.nn.functional.interpolate(x, scale_factor=((h + 0.1) / M, (w + 0.1) / M),
//           mode="bicubic", antialias=False, align_corners=False)[0].permute(1, 2, 0)
//   print([round(float(y[i, j, c]), 6) for i, j, c in ((0, 0, 0), (0, 3, 0))])  # the indices below
TEST_CASE("DINOv2 position embeddings are interpolated by scale factor as the official code",
          "[model]") {
  SECTION("4 x 4 grid, 2 channels, to 3 x 6 (down in h, up in w)") {
    const auto a =
        torch::tensor(std::vector<float>{0, 1, 2, -1, 5,  0, 1, 3, 3,  2, -2, 0, 4, 1,  0, -3,
                                         1, 0, 6, 2,  -1, 4, 2, 1, -3, 1, 0,  5, 2, -2, 7, 0})
            .reshape({4, 4, 2});
    const auto vit = with_positions(a);
    const auto pos = vit->positions(3, 6);
    REQUIRE(pos.sizes() == torch::IntArrayRef({1, 1 + 3 * 6, 2}));
    CHECK(torch::equal(pos[0][0], torch::full({2}, 9.0)));  // CLS passes through
    const auto patches = pos[0].slice(0, 1).reshape({3, 6, 2});
    CHECK(patches[0][0][0].item<double>() == near(0.307721));
    CHECK(patches[0][3][0].item<double>() == near(4.726093));
    CHECK(patches[1][2][1].item<double>() == near(0.995503));
    CHECK(patches[2][5][0].item<double>() == near(6.128353));
    // Resizing to 3 x 6 by size (the old code) gives 0.393945, 4.790587, 1.212891, 6.73679 here.
    CHECK((resized_to_size(a, 3, 6) - patches).abs().max().item<double>() > 0.5);
  }
  SECTION("5 x 5 grid, 1 channel, to 7 x 5 (up in h, the stored width)") {
    const auto b = torch::tensor(std::vector<float>{0, 4, 1, -2, 3, 2, -1, 5,  0, 1, 6, 2, -3,
                                                    4, 0, 1, 0,  2, 7, -1, -2, 3, 1, 0, 5})
                       .reshape({5, 5, 1});
    const auto vit = with_positions(b);
    const auto pos = vit->positions(7, 5);
    REQUIRE(pos.sizes() == torch::IntArrayRef({1, 1 + 7 * 5, 1}));
    const auto patches = pos[0].slice(0, 1).reshape({7, 5, 1});
    CHECK(patches[0][0][0].item<double>() == near(-0.193972));
    CHECK(patches[2][1][0].item<double>() == near(-0.738343));
    CHECK(patches[3][2][0].item<double>() == near(-2.943866));
    CHECK(patches[6][4][0].item<double>() == near(4.885341));
    // By size: -0.157435, -0.667638, -3.0, 5.472303.
    CHECK((resized_to_size(b, 7, 5) - patches).abs().max().item<double>() > 0.5);
  }
  SECTION("the stored grid is returned unchanged") {
    const auto vit = with_positions(torch::randn({4, 4, 2}));
    CHECK(torch::equal(vit->positions(4, 4), vit->pos_embed));
  }
}
