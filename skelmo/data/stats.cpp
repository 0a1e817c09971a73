#include "skelmo/data/stats.h"

#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "skelmo/core/files.h"
#include "skelmo/render/preview.h"

namespace skelmo::data {
namespace {

namespace fs = std::filesystem;

// A bar chart of value -> count with axis labels, RGB.
cv::Mat histogram(const std::map<int, int>& counts, const std::string& title,
                  const std::string& x_label) {
  const int width = 720, height = 360, left = 60, right = 20, top = 40, bottom = 50;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  if (counts.empty()) return image;
  const int lo = counts.begin()->first, hi = counts.rbegin()->first;
  int peak = 1;
  for (const auto& item : counts) peak = std::max(peak, item.second);
  const double bar = double(width - left - right) / double(hi - lo + 1);
  const auto ink = cv::Scalar(40, 40, 40);
  for (const auto& [value, count] : counts) {
    const int x0 = left + int((value - lo) * bar), x1 = left + int((value - lo + 1) * bar) - 1;
    const int y = height - bottom - int(double(count) / peak * (height - top - bottom));
    cv::rectangle(image, {x0, y}, {std::max(x0, x1 - 1), height - bottom}, cv::Scalar(70, 120, 200),
                  cv::FILLED);
  }
  cv::line(image, {left, height - bottom}, {width - right, height - bottom}, ink);
  cv::line(image, {left, top}, {left, height - bottom}, ink);
  const int step = std::max(1, (hi - lo + 1) / 10);
  for (int v = lo; v <= hi; v += step)
    cv::putText(image, std::to_string(v), {left + int((v - lo + 0.2) * bar), height - bottom + 18},
                cv::FONT_HERSHEY_SIMPLEX, 0.4, ink);
  cv::putText(image, std::to_string(peak), {5, top + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink);
  cv::putText(image, "0", {40, height - bottom}, cv::FONT_HERSHEY_SIMPLEX, 0.4, ink);
  cv::putText(image, title, {left, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.6, ink);
  cv::putText(image, x_label, {width / 2 - 40, height - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.5, ink);
  return image;
}

// Samples per motion (rows) and category (columns).
std::string motion_table(const std::map<std::string, std::map<std::string, int>>& by_motion,
                         const std::set<std::string>& categories) {
  std::ostringstream md;
  md << "\n## Per motion and category\n\n| motion |";
  for (const auto& c : categories) md << " " << c << " |";
  md << " total |\n|---|";
  for (size_t i = 0; i <= categories.size(); ++i) md << "---:|";
  md << "\n";
  for (const auto& [motion, per] : by_motion) {
    int total = 0;
    md << "| " << motion << " |";
    for (const auto& c : categories) {
      const auto found = per.find(c);
      const int n = found == per.end() ? 0 : found->second;
      total += n;
      md << " " << (n ? std::to_string(n) : "") << " |";
    }
    md << " " << total << " |\n";
  }
  return md.str();
}

// The imported characters' species: characters and samples per split ("" without any).
std::string species_table(const std::map<std::string, std::map<std::string, int>>& by_species,
                          const std::map<std::string, std::set<std::string>>& sources) {
  if (by_species.empty()) return "";
  std::ostringstream md;
  md << "\n## Per species (imported characters)\n\n| species | characters | train | val | test "
        "|\n|---|---:|---:|---:|---:|\n";
  for (const auto& [species, splits] : by_species) {
    auto get = [&](const char* split) {
      const auto found = splits.find(split);
      return found == splits.end() ? 0 : found->second;
    };
    md << "| " << species << " | " << sources.at(species).size() << " | " << get("train") << " | "
       << get("val") << " | " << get("test") << " |\n";
  }
  return md.str();
}

}  // namespace

StatsFiles write_stats(const Dataset& dataset, const std::string& report_dir,
                       int characters_per_category) {
  create_directories_or_throw(report_dir, "--out");
  StatsFiles files{(fs::path(report_dir) / "stats.md").string(),
                   (fs::path(report_dir) / "joints.png").string(),
                   (fs::path(report_dir) / "frames.png").string(),
                   (fs::path(report_dir) / "characters.png").string(),
                   (fs::path(report_dir) / "videos.png").string()};
  const auto& samples = dataset.samples();
  std::map<std::string, std::map<std::string, int>> by_category;  // category -> split -> n
  std::map<std::string, std::map<std::string, int>> by_motion;    // motion -> category -> n
  std::map<std::string, int> by_reason;
  std::map<std::string, std::map<std::string, int>> by_species;  // species -> split -> n
  std::map<std::string, std::set<std::string>> species_sources;  // species -> characters
  std::map<std::string, std::pair<int, int>> joint_range;        // category -> (min, max)
  std::map<int, int> joints, frames;
  std::set<std::string> categories;
  for (const SampleInfo& s : samples) {
    ++by_category[s.category][to_string(s.split)];
    ++by_motion[s.motion][s.category];
    ++by_reason[to_string(s.split) + " / " + s.split_reason];
    if (!s.species.empty()) {
      ++by_species[s.species][to_string(s.split)];
      species_sources[s.species].insert(s.source);
    }
    ++joints[s.joints];
    ++frames[s.frames];
    categories.insert(s.category);
    auto [it, fresh] = joint_range.emplace(s.category, std::make_pair(s.joints, s.joints));
    if (!fresh)
      it->second = {std::min(it->second.first, s.joints), std::max(it->second.second, s.joints)};
  }

  std::ostringstream md;
  md << "# Dataset `" << dataset.dir() << "`\n\n"
     << samples.size() << " samples, format version " << dataset.info().value("version", 0) << ", "
     << dataset.info().value("frames", 0) << "-frame windows at " << dataset.info().value("fps", 0)
     << " fps, " << dataset.info().value("image_size", 0) << " px videos, "
     << dataset.info().value("views", 0) << " views.\n\n"
     << "## Per category\n\n| category | joints | train | val | test | total |\n"
     << "|---|---|---:|---:|---:|---:|\n";
  for (const auto& [category, splits] : by_category) {
    int total = 0;
    for (const auto& item : splits) total += item.second;
    auto get = [&](const char* split) {
      const auto found = splits.find(split);
      return found == splits.end() ? 0 : found->second;
    };
    md << "| " << category << " | " << joint_range[category].first << "-"
       << joint_range[category].second << " | " << get("train") << " | " << get("val") << " | "
       << get("test") << " | " << total << " |\n";
  }
  md << species_table(by_species, species_sources);
  md << motion_table(by_motion, categories);
  md << "\n## Splits\n\n| split / reason | samples |\n|---|---:|\n";
  for (const auto& [reason, n] : by_reason) md << "| " << reason << " | " << n << " |\n";
  render::write_png(files.joints_png, histogram(joints, "samples per joint count", "joints"));
  render::write_png(files.frames_png, histogram(frames, "samples per window length", "frames"));

  // A static view of the first few samples of every category.
  std::vector<cv::Mat> images, frames_shown;
  std::vector<std::string> labels, frame_labels;
  std::map<std::string, int> shown;
  constexpr int kFramesShown = 5;
  for (size_t i = 0; i < samples.size(); ++i) {
    const SampleInfo& s = samples[i];
    if (shown[s.category] >= characters_per_category) continue;
    ++shown[s.category];
    const Sample sample = dataset.read(int64_t(i));
    if (sample.views.empty()) continue;
    // The second view looks from the front left and above: limbs hide each other less.
    images.push_back(
        decode_image(sample.views[std::min<size_t>(1, sample.views.size() - 1)], sample.info.id));
    labels.push_back(s.category + " " + std::to_string(s.joints) + "j " + s.motion);
    if (shown[s.category] == 1)  // the category's first sample: frames across its window
      for (int k = 0; k < kFramesShown; ++k) {
        const int l = k * (sample.num_frames() - 1) / (kFramesShown - 1);
        frames_shown.push_back(decode_image(sample.video[size_t(l)], sample.info.id));
        frame_labels.push_back(k == 0 ? s.category + " " + s.motion : "frame " + std::to_string(l));
      }
  }
  md << "\n![joints](joints.png)\n![frames](frames.png)\n";
  if (!images.empty()) {
    render::write_png(files.sheet_png,
                      render::contact_sheet(images, characters_per_category * 2, 160, labels));
    md << "![characters](characters.png)\n";
  }
  if (!frames_shown.empty()) {
    render::write_png(files.videos_png,
                      render::contact_sheet(frames_shown, kFramesShown, 128, frame_labels));
    md << "![videos](videos.png)\n";
  }
  // Last: a stats.md on disk links only plots that were written (a damaged sample stops above).
  write_file_atomic(files.markdown, md.str());
  return files;
}

}  // namespace skelmo::data
