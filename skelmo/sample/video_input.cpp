#include "skelmo/sample/video_input.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "skelmo/core/error.h"

namespace skelmo::sample {
namespace {

namespace fs = std::filesystem;

// The source frame output frame i shows; a small epsilon keeps exact ratios (24 -> 24, 48 -> 24)
// from rounding the wrong way.
int64_t source_index(int64_t i, double ratio) {
  return int64_t(std::floor(double(i) * ratio + 0.5 + 1e-9));
}

bool is_frame_file(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

// Feeds normalized source frames in order and keeps the resampled ones.
class Resampler {
 public:
  Resampler(const VideoInputOptions& options, double source_fps, const std::string& path)
      : options_(options), ratio_(source_fps / double(options.fps)), path_(path) {}

  bool full() const {
    return options_.max_frames > 0 && int(frames_.size()) >= options_.max_frames;
  }
  // The source frame `s` is needed by at least one output frame.
  bool wanted(int64_t s) const { return !full() && source_index(next_, ratio_) == s; }
  void add(int64_t s, const cv::Mat& frame) {
    if (!wanted(s)) return;
    const cv::Mat rgb = normalize_frame(frame, options_.size);
    while (!full() && source_index(next_, ratio_) == s) {
      if (options_.max_frames == 0 && int64_t(frames_.size()) >= options_.frame_limit)
        throw InputError(path_ + ": more than " + std::to_string(options_.frame_limit) +
                         " frames at " + std::to_string(int(options_.fps)) +
                         " fps after resampling (sample.max_video_frames; --max-frames N takes "
                         "the first N)");
      frames_.push_back(rgb);
      ++next_;
    }
  }
  std::vector<cv::Mat> take() { return std::move(frames_); }

 private:
  const VideoInputOptions& options_;
  double ratio_;
  std::string path_;
  int64_t next_ = 0;
  std::vector<cv::Mat> frames_;
};

// Opens a video with FFmpeg (then any other backend) without the libraries' own messages on
// stderr for files they cannot read: the error we throw says it in one line.
void open_quietly(cv::VideoCapture& capture, const std::string& path) {
  ::setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);  // AV_LOG_QUIET; read once, at FFmpeg's first use
  const auto level = cv::utils::logging::getLogLevel();
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  if (!capture.open(path, cv::CAP_FFMPEG)) capture.open(path, cv::CAP_ANY);
  cv::utils::logging::setLogLevel(level);
}

}  // namespace

cv::Mat normalize_frame(const cv::Mat& frame, int size) {
  const int side = std::min(frame.cols, frame.rows);
  const cv::Rect square((frame.cols - side) / 2, (frame.rows - side) / 2, side, side);
  cv::Mat resized;
  cv::resize(frame(square), resized, {size, size}, 0, 0,
             side > size ? cv::INTER_AREA : cv::INTER_LINEAR);
  cv::Mat rgb;
  const int code = resized.channels() == 1   ? cv::COLOR_GRAY2RGB
                   : resized.channels() == 4 ? cv::COLOR_BGRA2RGB
                                             : cv::COLOR_BGR2RGB;
  cv::cvtColor(resized, rgb, code);
  if (rgb.depth() != CV_8U) rgb.convertTo(rgb, CV_8U);
  return rgb;
}

std::vector<int> resample_indices(int source_frames, double source_fps, double fps) {
  std::vector<int> out;
  const double ratio = source_fps / fps;
  for (int64_t i = 0;; ++i) {
    const int64_t s = source_index(i, ratio);
    if (s >= source_frames) break;
    out.push_back(int(s));
  }
  return out;
}

DrivingVideo read_driving_video(const std::string& path, const VideoInputOptions& options) {
  if (options.size < 1 || options.fps <= 0 || options.source_fps < 0)
    throw Error("read_driving_video: size and fps must be positive");
  if (!fs::exists(path)) throw InputError(path + ": no such video file or frames folder");
  DrivingVideo video;
  video.source = path;
  video.fps = options.fps;
  nlohmann::json& r = video.record;
  r["source"] = path;
  int width = 0, height = 0;
  int64_t source_frames = 0;
  double source_fps = options.source_fps;
  std::string fps_from = options.source_fps > 0 ? "--fps" : "data.fps (assumed)";

  if (fs::is_directory(path)) {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(path))
      if (entry.is_regular_file() && is_frame_file(entry.path())) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw InputError(path + ": no PNG or JPEG frames in the folder");
    if (source_fps <= 0) source_fps = options.fps;
    Resampler resampler(options, source_fps, path);
    for (size_t s = 0; s < files.size() && !resampler.full(); ++s) {
      if (!resampler.wanted(int64_t(s))) continue;
      cv::Mat frame;
      try {  // OpenCV refuses images over its pixel limit with an exception
        frame = cv::imread(files[s].string(), cv::IMREAD_COLOR);
      } catch (const cv::Exception& e) {
        throw InputError(files[s].string() + ": cannot decode the image (" + e.err + ")");
      }
      if (frame.empty()) throw InputError(files[s].string() + ": cannot decode the image");
      if (s == 0) width = frame.cols, height = frame.rows;
      resampler.add(int64_t(s), frame);
    }
    source_frames = int64_t(files.size());
    video.frames = resampler.take();
    r["kind"] = "frames";
  } else {
    cv::VideoCapture capture;
    open_quietly(capture, path);
    if (!capture.isOpened()) throw InputError(path + ": cannot read as a video");
    const double file_fps = capture.get(cv::CAP_PROP_FPS);
    if (options.source_fps <= 0) {
      const bool known = std::isfinite(file_fps) && file_fps > 0 && file_fps < 1000;
      source_fps = known ? file_fps : options.fps;
      fps_from = known ? "file" : "data.fps (the file gives none)";
    }
    Resampler resampler(options, source_fps, path);
    cv::Mat frame;
    for (int64_t s = 0; !resampler.full() && capture.read(frame); ++s) {
      if (frame.empty()) break;
      if (s == 0) width = frame.cols, height = frame.rows;
      resampler.add(s, frame);
      source_frames = s + 1;
    }
    video.frames = resampler.take();
    r["kind"] = "video";
  }
  if (video.frames.empty() || width < 1 || height < 1)
    throw InputError(path + ": no frames could be read");

  const int side = std::min(width, height);
  r["width"] = width;
  r["height"] = height;
  r["source_fps"] = source_fps;
  r["source_fps_from"] = fps_from;
  r["source_frames"] = source_frames;  // read (reading stops once max_frames are kept)
  r["crop"] = {{"x", (width - side) / 2}, {"y", (height - side) / 2}, {"side", side}};
  r["size"] = options.size;
  r["interpolation"] = side > options.size ? "area" : "linear";
  r["fps"] = options.fps;
  r["frames"] = video.frames.size();
  r["max_frames"] = options.max_frames;
  return video;
}

}  // namespace skelmo::sample
