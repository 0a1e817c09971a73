#pragma once
// Procedural part textures: one atlas per character with one horizontal band per Part, each band
// its own colours and pattern (stripes, rings, spots, gradient, checker, mottled), so a part's
// appearance says what it is (texture-semantic injection reads this, paper Sec. 4.2).
#include <opencv2/core.hpp>

#include "skelmo/zoo/character.h"
#include "skelmo/zoo/random.h"

namespace skelmo::zoo {

constexpr int kAtlasWidth = 128, kAtlasBand = 32;

// The atlas: kAtlasWidth x (kAtlasBand * number of parts), CV_8UC3 RGB. Draws from `rng` in a
// fixed order.
cv::Mat part_atlas(Rng& rng);

// The v coordinate in the atlas of a piece's v in [0, 1] on `part`'s band (a margin keeps
// filtering inside the band).
float atlas_v(Part part, float v);

}  // namespace skelmo::zoo
