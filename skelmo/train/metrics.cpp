#include "skelmo/train/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "skelmo/core/error.h"
#include "skelmo/core/files.h"

namespace skelmo::train {
namespace {

struct Series {
  std::string name;
  cv::Scalar color;  // BGR
  std::vector<cv::Point2d> points;
};

// The (step, value) points of the lines that hold a finite number at `pointer` (a JSON
// pointer, e.g. "/mpjpe_by/unseen_family/rest").
std::vector<cv::Point2d> pick(const std::vector<nlohmann::json>& lines,
                              const std::string& pointer) {
  const nlohmann::json::json_pointer at(pointer);
  std::vector<cv::Point2d> out;
  for (const auto& line : lines) {
    if (!line.contains(at) || !line.contains("step") || !line[at].is_number()) continue;
    const double y = line[at].get<double>();
    if (std::isfinite(y)) out.push_back({line["step"].get<double>(), y});
  }
  return out;
}

// Where a metrics line keeps the validation MPJPE figures (JSON pointers): of all val samples,
// and of the unseen family alone (validation.cpp writes both).
struct MpjpeKeys {
  const char *model, *rest, *swapped, *tracks_alone, *origin;
};
constexpr MpjpeKeys kAllSamples{"/mpjpe", "/mpjpe_rest", "/mpjpe_swapped", "/mpjpe_tracks_alone",
                                "/mpjpe_origin"};
constexpr MpjpeKeys kUnseenFamily{"/mpjpe_by/unseen_family/mpjpe", "/mpjpe_by/unseen_family/rest",
                                  "/mpjpe_by/unseen_family/swapped",
                                  "/mpjpe_by/unseen_family/tracks_alone",
                                  "/mpjpe_by/unseen_family/origin"};

// model, rest pose, swapped video, and tracks alone and the searched root when the run has them.
std::vector<Series> mpjpe_series(const std::vector<nlohmann::json>& lines, const MpjpeKeys& keys) {
  std::vector<Series> series = {{"model", {200, 90, 30}, pick(lines, keys.model)},
                                {"rest pose", {120, 120, 120}, pick(lines, keys.rest)},
                                {"swapped video", {40, 40, 220}, pick(lines, keys.swapped)}};
  auto tracks = pick(lines, keys.tracks_alone);
  if (!tracks.empty()) series.push_back({"tracks alone", {30, 160, 200}, std::move(tracks)});
  auto origin = pick(lines, keys.origin);
  if (!origin.empty()) series.push_back({"searched root", {40, 160, 40}, std::move(origin)});
  return series;
}

std::string label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// One panel in `area` of `canvas`: axes, 5 ticks per axis, the series and a legend.
void draw_panel(cv::Mat& canvas, const cv::Rect& area, const std::string& title,
                const std::vector<Series>& series, bool log_y) {
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar ink(40, 40, 40), grid(225, 225, 225);
  const cv::Rect plot(area.x + 60, area.y + 30, area.width - 80, area.height - 70);
  cv::putText(canvas, title, {area.x + 60, area.y + 20}, font, 0.5, ink, 1, cv::LINE_AA);
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  const auto fy = [&](double y) { return log_y ? std::log10(std::max(y, 1e-12)) : y; };
  for (const auto& s : series)
    for (const auto& p : s.points) {
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x);
      y0 = std::min(y0, fy(p.y)), y1 = std::max(y1, fy(p.y));
    }
  cv::rectangle(canvas, plot, ink, 1);
  if (x0 > x1) {
    cv::putText(canvas, "no data yet", {plot.x + 10, plot.y + 20}, font, 0.45, ink, 1, cv::LINE_AA);
    return;
  }
  if (x1 - x0 < 1) x1 = x0 + 1;
  if (y1 - y0 < 1e-9) y0 -= 0.5, y1 += 0.5;
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad, y1 += pad;
  const auto to_pixel = [&](const cv::Point2d& p) {
    return cv::Point(int(plot.x + (p.x - x0) / (x1 - x0) * plot.width),
                     int(plot.y + plot.height - (fy(p.y) - y0) / (y1 - y0) * plot.height));
  };
  for (int i = 0; i <= 4; ++i) {
    const double u = i / 4.0;
    const int py = int(plot.y + plot.height - u * plot.height);
    const int px = int(plot.x + u * plot.width);
    cv::line(canvas, {plot.x + 1, py}, {plot.x + plot.width - 1, py}, grid, 1);
    const double yv = y0 + u * (y1 - y0);
    cv::putText(canvas, label(log_y ? std::pow(10.0, yv) : yv), {area.x + 2, py + 4}, font, 0.38,
                ink, 1, cv::LINE_AA);
    cv::putText(canvas, label(x0 + u * (x1 - x0)), {px - 12, plot.y + plot.height + 16}, font, 0.38,
                ink, 1, cv::LINE_AA);
  }
  cv::putText(canvas, "step", {plot.x + plot.width / 2 - 12, plot.y + plot.height + 34}, font, 0.4,
              ink, 1, cv::LINE_AA);
  int legend_y = plot.y + 16;
  for (const auto& s : series) {
    std::vector<cv::Point> pixels;
    for (const auto& p : s.points) pixels.push_back(to_pixel(p));
    if (pixels.size() > 1) cv::polylines(canvas, pixels, false, s.color, 2, cv::LINE_AA);
    for (const auto& p : pixels)
      if (s.points.size() < 60) cv::circle(canvas, p, 3, s.color, cv::FILLED, cv::LINE_AA);
    cv::line(canvas, {plot.x + plot.width - 150, legend_y - 4},
             {plot.x + plot.width - 130, legend_y - 4}, s.color, 2);
    cv::putText(canvas, s.name, {plot.x + plot.width - 125, legend_y}, font, 0.4, ink, 1,
                cv::LINE_AA);
    legend_y += 16;
  }
}

}  // namespace

std::vector<nlohmann::json> read_metrics(const std::string& path) {
  std::vector<nlohmann::json> lines;
  std::ifstream in(path);
  int number = 0;
  for (std::string text; std::getline(in, text);) {
    ++number;
    if (text.empty()) continue;
    try {
      lines.push_back(nlohmann::json::parse(text));
    } catch (const nlohmann::json::exception& e) {
      throw InputError(path + ":" + std::to_string(number) + ": not a JSON line (" + e.what() +
                       ")");
    }
  }
  return lines;
}

MetricsLog::MetricsLog(std::string path, int64_t resume_step) : path_(std::move(path)) {
  if (resume_step < 0 || !std::filesystem::exists(path_)) return;
  for (auto& line : read_metrics(path_))
    if (line.value("step", int64_t(0)) <= resume_step) lines_.push_back(std::move(line));
  std::string text;
  for (const auto& line : lines_) text += line.dump() + "\n";
  write_file_atomic(path_, text);
}

void MetricsLog::append(const nlohmann::json& line) {
  std::ofstream out(path_, std::ios::app);
  out << line.dump() << "\n";
  out.flush();
  if (!out) throw Error(path_ + ": cannot append metrics");
  lines_.push_back(line);
}

void draw_curves(const std::string& png_path, const std::vector<nlohmann::json>& lines) {
  // loss | val MPJPE of all samples | of the unseen family alone (issue 7's criterion), when
  // the val split has one.
  const auto unseen = mpjpe_series(lines, kUnseenFamily);
  const bool has_unseen = !unseen.front().points.empty();
  cv::Mat canvas(400, has_unseen ? 1500 : 1000, CV_8UC3, cv::Scalar(255, 255, 255));
  draw_panel(canvas, {0, 0, 500, 400}, "train loss (log)",
             {{"loss", {200, 90, 30}, pick(lines, "/loss")},
              {"val loss", {40, 160, 40}, pick(lines, "/val_loss")}},
             true);
  draw_panel(canvas, {500, 0, 500, 400}, "val MPJPE (normalized units)",
             mpjpe_series(lines, kAllSamples), false);
  if (has_unseen)
    draw_panel(canvas, {1000, 0, 500, 400}, "val MPJPE, unseen family", unseen, false);
  std::vector<uchar> png;
  if (!cv::imencode(".png", canvas, png)) throw Error(png_path + ": PNG encoding failed");
  write_file_atomic(png_path, std::string(png.begin(), png.end()));
}

}  // namespace skelmo::train
