#pragma once
// A progress bar with rate and ETA for long work. On a terminal it redraws one stderr line;
// otherwise (CI, pipes, logs) it logs a line at every 10% so output stays readable.
#include <chrono>
#include <cstdint>
#include <string>

namespace skelmo {

// "1:05:03", "4:07", "0:09": hours only when needed.
std::string format_duration(double seconds);

// "[gemm] [########............] 12/30 40% 3.1/s ETA 0:06"
std::string format_progress(const std::string& label, int64_t done, int64_t total,
                            double elapsed_s);

class Progress {
 public:
  Progress(std::string label, int64_t total);
  ~Progress();
  void advance(int64_t n = 1);
  void finish();

 private:
  void draw(bool final);
  std::string label_;
  int64_t total_, done_ = 0;
  int last_decile_ = -1;
  bool tty_, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace skelmo
