#include "skelmo/core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include "skelmo/core/log.h"

namespace skelmo {

std::string format_duration(double seconds) {
  const auto s = static_cast<int64_t>(std::max(0.0, seconds) + 0.5);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", long(s / 3600), long(s / 60 % 60),
                  long(s % 60));
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", long(s / 60), long(s % 60));
  return buf;
}

std::string format_progress(const std::string& label, int64_t done, int64_t total,
                            double elapsed_s) {
  constexpr int kWidth = 20;
  const double fraction = total > 0 ? std::clamp(double(done) / double(total), 0.0, 1.0) : 1.0;
  const int filled = static_cast<int>(fraction * kWidth);
  const double rate = elapsed_s > 0 ? double(done) / elapsed_s : 0.0;
  std::string eta = "?";
  if (done >= total)
    eta = format_duration(elapsed_s);
  else if (rate > 0)
    eta = format_duration(double(total - done) / rate);
  char buf[256];
  std::snprintf(buf, sizeof buf, "[%s] [%s%s] %ld/%ld %3.0f%% %.3g/s %s %s", label.c_str(),
                std::string(filled, '#').c_str(), std::string(kWidth - filled, '.').c_str(),
                long(done), long(total), fraction * 100.0, rate, done >= total ? "took" : "ETA",
                eta.c_str());
  return buf;
}

Progress::Progress(std::string label, int64_t total)
    : label_(std::move(label)),
      total_(total),
      tty_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() {
  if (!finished_ && tty_) std::fputs("\n", stderr);
}

void Progress::advance(int64_t n) {
  done_ += n;
  draw(false);
}

void Progress::finish() {
  if (finished_) return;
  draw(true);
  finished_ = true;
}

void Progress::draw(bool final) {
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const std::string text = format_progress(label_, done_, total_, elapsed);
  if (tty_) {
    if (!final && now - last_draw_ < std::chrono::milliseconds(100) && done_ < total_) return;
    last_draw_ = now;
    std::fprintf(stderr, "\r%s\033[K%s", text.c_str(), final ? "\n" : "");
    std::fflush(stderr);
    return;
  }
  const int decile = total_ > 0 ? static_cast<int>(10 * done_ / total_) : 10;
  if (decile > last_decile_ || final) {
    if (final && decile == last_decile_) return;
    last_decile_ = decile;
    log::get("progress")->info("{}", text);
  }
}

}  // namespace skelmo
