#include "skelmo/render/preview.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "skelmo/core/error.h"
#include "skelmo/core/files.h"

namespace skelmo::render {

void draw_skeleton(cv::Mat& image, const Camera& camera, const JointPositions& positions, int frame,
                   const std::vector<int>& parents, const cv::Scalar& color) {
  const int J = positions.joints;
  const float near = 1e-3f;
  std::vector<cv::Point2f> pixels(J);
  std::vector<bool> in_front(J);
  for (int j = 0; j < J; ++j) {
    const Eigen::Vector3f c = camera.to_camera(positions.at(frame, j));
    in_front[j] = c.z() > near;
    if (in_front[j]) {
      const Eigen::Vector2f p = camera.project_camera(c);
      pixels[j] = {p.x() - 0.5f, p.y() - 0.5f};  // OpenCV draws at integer pixel centres
    }
  }
  const int thickness = std::max(1, image.cols / 160);
  for (int j = 0; j < J; ++j)
    if (parents[j] >= 0 && in_front[j] && in_front[parents[j]])
      cv::line(image, pixels[parents[j]], pixels[j], color, thickness, cv::LINE_AA);
  for (int j = 0; j < J; ++j)
    if (in_front[j])
      cv::circle(image, pixels[j], thickness + 1, {20, 20, 20}, cv::FILLED, cv::LINE_AA);
}

cv::Mat skeleton_image(const Camera& camera, const JointPositions& positions, int frame,
                       const std::vector<int>& parents) {
  cv::Mat image(camera.height, camera.width, CV_8UC3, cv::Scalar(250, 250, 250));
  draw_skeleton(image, camera, positions, frame, parents);
  return image;
}

std::vector<cv::Mat> side_by_side(const std::vector<std::vector<cv::Mat>>& columns) {
  size_t L = 0;
  for (const auto& column : columns) {
    if (column.empty()) throw InputError("side_by_side: a column has no frames");
    L = std::max(L, column.size());
  }
  std::vector<cv::Mat> out;
  if (columns.empty()) return out;
  const int height = columns[0][0].rows;
  for (size_t l = 0; l < L; ++l) {
    std::vector<cv::Mat> row;
    for (const auto& column : columns) {
      const cv::Mat& f = column[std::min(l, column.size() - 1)];
      cv::Mat scaled;
      cv::resize(f, scaled, {std::max(1, f.cols * height / std::max(1, f.rows)), height}, 0, 0,
                 cv::INTER_AREA);
      row.push_back(scaled);
    }
    cv::Mat joined;
    cv::hconcat(row, joined);
    out.push_back(joined);
  }
  return out;
}

cv::Mat contact_sheet(const std::vector<cv::Mat>& images, int columns, int cell,
                      const std::vector<std::string>& labels) {
  if (images.empty() || columns < 1 || cell < 1)
    throw InputError("contact_sheet: needs at least one image, one column and a cell size");
  const int rows = (int(images.size()) + columns - 1) / columns;
  cv::Mat sheet(rows * cell, columns * cell, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < images.size(); ++i) {
    cv::Mat tile = sheet(cv::Rect(int(i) % columns * cell, int(i) / columns * cell, cell, cell));
    cv::resize(images[i], tile, tile.size(), 0, 0, cv::INTER_AREA);
    if (i < labels.size())
      cv::putText(tile, labels[i], {4, cell - 6}, cv::FONT_HERSHEY_SIMPLEX, cell / 400.0, {0, 0, 0},
                  1, cv::LINE_AA);
  }
  return sheet;
}

void write_png(const std::string& path, const cv::Mat& rgb) {
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<uchar> png;
  if (!cv::imencode(".png", bgr, png)) throw Error(path + ": PNG encoding failed");
  write_file_atomic(path, std::string(png.begin(), png.end()));
}

}  // namespace skelmo::render
