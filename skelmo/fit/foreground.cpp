#include "skelmo/fit/foreground.h"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "skelmo/core/error.h"

namespace skelmo::fit {

cv::Mat foreground_mask(const cv::Mat& rgb, int threshold) {
  if (rgb.type() != CV_8UC3 || rgb.rows < 2 || rgb.cols < 2)
    throw InputError("foreground_mask: expects an 8-bit RGB image of at least 2x2 pixels");
  // Row r's backdrop: the median colour, channel by channel, of the kSide outermost columns on
  // each side over rows r - kBand .. r + kBand (a gradient's colour changes down the frame, not
  // across it).
  constexpr int kSide = 2, kBand = 2;
  const int side = std::min(kSide, rgb.cols / 2);
  cv::Mat backdrop(rgb.rows, 1, CV_8UC3);
  std::array<std::vector<uchar>, 3> border;
  for (int r = 0; r < rgb.rows; ++r) {
    for (auto& c : border) c.clear();
    for (int y = std::max(0, r - kBand); y <= std::min(rgb.rows - 1, r + kBand); ++y)
      for (int i = 0; i < side; ++i)
        for (int x : {i, rgb.cols - 1 - i}) {
          const cv::Vec3b& p = rgb.at<cv::Vec3b>(y, x);
          for (int c = 0; c < 3; ++c) border[size_t(c)].push_back(p[c]);
        }
    for (int c = 0; c < 3; ++c) {
      auto& v = border[size_t(c)];
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      backdrop.at<cv::Vec3b>(r, 0)[c] = v[v.size() / 2];
    }
  }
  cv::Mat mask = differs_from(rgb, cv::repeat(backdrop, 1, rgb.cols), threshold);
  // Specks of fewer than kSpeck pixels are noise. No morphological opening: it would cut the
  // thin limbs of small figures (a 2-pixel leg).
  constexpr int kSpeck = 3;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  for (int i = 1; i < n; ++i)
    if (stats.at<int>(i, cv::CC_STAT_AREA) < kSpeck) mask.setTo(0, labels == i);
  return mask;
}

cv::Mat differs_from(const cv::Mat& rgb, const cv::Mat& backdrop, int threshold) {
  cv::Mat difference, channels[3];
  cv::absdiff(rgb, backdrop, difference);
  cv::split(difference, channels);
  return cv::max(cv::max(channels[0], channels[1]), channels[2]) > threshold;
}

bool plain_backdrop(const cv::Mat& rgb, int threshold) {
  std::vector<int> differences;
  for (int r = 0; r < rgb.rows; ++r) {
    const cv::Vec3b &left = rgb.at<cv::Vec3b>(r, 0), &right = rgb.at<cv::Vec3b>(r, rgb.cols - 1);
    int d = 0;
    for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(left[c]) - int(right[c])));
    differences.push_back(d);
  }
  if (differences.empty()) return false;
  std::nth_element(differences.begin(), differences.begin() + differences.size() / 2,
                   differences.end());
  return differences[differences.size() / 2] <= threshold;
}

}  // namespace skelmo::fit
