#include "skelmo/sample/video_input.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "skelmo/core/error.h"
#include "skelmo/core/image_size.h"
#include "skelmo/sample/subject_framing.h"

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
  using Normalize = std::function<cv::Mat(const cv::Mat&)>;
  Resampler(const VideoInputOptions& options, double source_fps, const std::string& path,
            Normalize normalize)
      : options_(options),
        ratio_(source_fps / double(options.fps)),
        path_(path),
        normalize_(std::move(normalize)) {}

  bool full() const {
    return options_.max_frames > 0 && int(frames_.size()) >= options_.max_frames;
  }
  // The source frame `s` is needed by at least one output frame.
  bool wanted(int64_t s) const { return !full() && source_index(next_, ratio_) == s; }
  void add(int64_t s, const cv::Mat& frame) {
    if (!wanted(s)) return;
    const cv::Mat rgb = normalize_(frame);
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
  Normalize normalize_;
  int64_t next_ = 0;
  std::vector<cv::Mat> frames_;
};

// Opens a video with FFmpeg (then OpenCV's own MJPEG reader) without the libraries' own messages
// on stderr for files they cannot read: the error we throw says it in one line. Only file
// readers: CAP_ANY would also try the camera backends (gPhoto2 scans the USB bus for a camera
// named like the file, and leaks what it found).
void open_quietly(cv::VideoCapture& capture, const std::string& path) {
  ::setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);  // AV_LOG_QUIET; read once, at FFmpeg's first use
  const auto level = cv::utils::logging::getLogLevel();
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  if (!capture.open(path, cv::CAP_FFMPEG)) capture.open(path, cv::CAP_OPENCV_MJPEG);
  cv::utils::logging::setLogLevel(level);
}

cv::Mat to_rgb(const cv::Mat& frame) {
  cv::Mat rgb;
  const int code = frame.channels() == 1   ? cv::COLOR_GRAY2RGB
                   : frame.channels() == 4 ? cv::COLOR_BGRA2RGB
                                           : cv::COLOR_BGR2RGB;
  cv::cvtColor(frame, rgb, code);
  if (rgb.depth() != CV_8U) rgb.convertTo(rgb, CV_8U);
  return rgb;
}

}  // namespace

cv::Mat normalize_frame(const cv::Mat& frame, int size) {
  return to_rgb(crop_square(frame, centre_square(frame.cols, frame.rows), size));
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

namespace {

// What reading a source says of it.
struct SourceInfo {
  std::string kind, fps_from;
  int width = 0, height = 0;
  int64_t frames = 0;  // read (reading stops once max_frames are kept)
  double fps = 0;
};

// The resampled frames of `path`, each made by `normalize` from the source frame (BGR, grey or
// BGRA, as OpenCV decodes it).
std::vector<cv::Mat> read_frames(const std::string& path, const VideoInputOptions& options,
                                 const Resampler::Normalize& normalize, SourceInfo& info) {
  info.fps = options.source_fps;
  info.fps_from = options.source_fps > 0 ? "--fps" : "data.fps (assumed)";
  std::vector<cv::Mat> frames;
  if (fs::is_directory(path)) {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(path))
      if (entry.is_regular_file() && is_frame_file(entry.path())) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw InputError(path + ": no PNG or JPEG frames in the folder");
    if (info.fps <= 0) info.fps = options.fps;
    Resampler resampler(options, info.fps, path, normalize);
    for (size_t s = 0; s < files.size() && !resampler.full(); ++s) {
      if (!resampler.wanted(int64_t(s))) continue;
      cv::Mat frame;
      std::ifstream in(files[s], std::ios::binary);
      const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                             std::istreambuf_iterator<char>());
      check_image_size(bytes.data(), bytes.size(), files[s].string());  // before decoding
      try {  // OpenCV refuses images over its pixel limit with an exception
        frame = cv::imdecode(bytes, cv::IMREAD_COLOR);
      } catch (const cv::Exception& e) {
        throw InputError(files[s].string() + ": cannot decode the image (" + e.err + ")");
      }
      if (frame.empty()) throw InputError(files[s].string() + ": cannot decode the image");
      if (s == 0) info.width = frame.cols, info.height = frame.rows;
      resampler.add(int64_t(s), frame);
    }
    info.frames = int64_t(files.size());
    frames = resampler.take();
    info.kind = "frames";
  } else {
    cv::VideoCapture capture;
    open_quietly(capture, path);
    if (!capture.isOpened()) throw InputError(path + ": cannot read as a video");
    const double file_fps = capture.get(cv::CAP_PROP_FPS);
    if (options.source_fps <= 0) {
      const bool known = std::isfinite(file_fps) && file_fps > 0 && file_fps < 1000;
      info.fps = known ? file_fps : options.fps;
      info.fps_from = known ? "file" : "data.fps (the file gives none)";
    }
    Resampler resampler(options, info.fps, path, normalize);
    cv::Mat frame;
    for (int64_t s = 0; !resampler.full() && capture.read(frame); ++s) {
      if (frame.empty()) break;
      if (s == 0) info.width = frame.cols, info.height = frame.rows;
      resampler.add(s, frame);
      info.frames = s + 1;
    }
    frames = resampler.take();
    info.kind = "video";
  }
  if (frames.empty() || info.width < 1 || info.height < 1)
    throw InputError(path + ": no frames could be read");
  return frames;
}

}  // namespace

DrivingVideo read_driving_video(const std::string& path, const VideoInputOptions& options) {
  if (options.size < 1 || options.fps <= 0 || options.source_fps < 0)
    throw Error("read_driving_video: size and fps must be positive");
  if (!fs::exists(path)) throw InputError(path + ": no such video file or frames folder");
  DrivingVideo video;
  video.source = path;
  video.fps = options.fps;
  SourceInfo info;
  SubjectFraming framing;
  if (options.rest) {
    // Pass 1: small copies to find the subject in; pass 2: the frames cut to its crop.
    double to_source = 1;
    const std::vector<cv::Mat> small = read_frames(
        path, options, [&](const cv::Mat& frame) { return to_rgb(small_copy(frame, &to_source)); },
        info);
    framing = frame_subject(small, to_source, info.width, info.height, *options.rest);
  }
  const auto crop_of = [&](const cv::Mat& frame) {
    return options.rest ? framing.crop : centre_square(frame.cols, frame.rows);
  };
  video.frames = read_frames(
      path, options,
      [&](const cv::Mat& frame) {
        return to_rgb(crop_square(frame, crop_of(frame), options.size));
      },
      info);

  nlohmann::json& r = video.record;
  r["source"] = path;
  const cv::Rect2d crop = options.rest ? framing.crop : centre_square(info.width, info.height);
  r["kind"] = info.kind;
  r["width"] = info.width;
  r["height"] = info.height;
  r["source_fps"] = info.fps;
  r["source_fps_from"] = info.fps_from;
  r["source_frames"] = info.frames;
  r["crop"] = {{"x", int(std::round(crop.x))},
               {"y", int(std::round(crop.y))},
               {"side", int(std::round(crop.width))}};
  if (options.rest) r["framing"] = framing.record();
  r["size"] = options.size;
  r["interpolation"] = crop.width > options.size ? "area" : "linear";
  r["fps"] = options.fps;
  r["frames"] = video.frames.size();
  r["max_frames"] = options.max_frames;
  return video;
}

}  // namespace skelmo::sample
