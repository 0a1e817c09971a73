#pragma once
// Pictures for people: skeletons drawn over frames, side-by-side videos (driving video | result |
// skeleton) and contact sheets of many characters. All images are RGB.
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include "skelmo/asset/skeleton.h"

#include "skelmo/render/camera.h"

namespace skelmo::render {

// Draws bones (joint to parent) and joints of `frame` of `positions` [L, J, 3] onto `image`,
// projected with `camera` (which must have the image's size).
void draw_skeleton(cv::Mat& image, const Camera& camera, const JointPositions& positions, int frame,
                   const std::vector<int>& parents, const cv::Scalar& color = {255, 64, 32});

// A blank RGB image of `camera`'s size with the skeleton drawn on it.
cv::Mat skeleton_image(const Camera& camera, const JointPositions& positions, int frame,
                       const std::vector<int>& parents);

// Frame l of the result is the l-th frames of all columns side by side (each resized to the first
// column's height; a shorter column repeats its last frame). Every column needs a frame.
std::vector<cv::Mat> side_by_side(const std::vector<std::vector<cv::Mat>>& columns);

// Images in a grid of `columns`, each resized to `cell` x `cell`, with an optional label each.
cv::Mat contact_sheet(const std::vector<cv::Mat>& images, int columns, int cell,
                      const std::vector<std::string>& labels = {});

// Writes an RGB image as PNG, atomically; throws Error if it cannot be encoded.
void write_png(const std::string& path, const cv::Mat& rgb);

}  // namespace skelmo::render
