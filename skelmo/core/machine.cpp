#include "skelmo/core/machine.h"

#include <malloc.h>
#include <torch/torch.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "skelmo/core/error.h"

namespace skelmo {

void keep_freed_memory() {
  mallopt(M_MMAP_MAX, 0);              // large blocks from the heap, reused once freed
  mallopt(M_TRIM_THRESHOLD, 1 << 30);  // the heap's free top is returned above 1 GB only
}

int configure_threads(int64_t requested) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = requested > 0 ? static_cast<int>(requested) : cores;
  at::set_num_threads(threads);
  return at::get_num_threads();
}

c10::Device resolve_device(Device device) {
  const bool cuda = torch::cuda::is_available();
  if (device == Device::cuda && !cuda)
    throw InputError("run.device: cuda requested, but this LibTorch has no CUDA or sees no GPU");
  return (device == Device::cpu || !cuda) ? c10::Device(c10::kCPU) : c10::Device(c10::kCUDA);
}

std::string blas_library() {
  std::ifstream maps("/proc/self/maps");
  for (std::string line; std::getline(maps, line);) {
    const auto slash = line.find('/');
    if (slash == std::string::npos) continue;
    const std::string path = line.substr(slash);
    if (path.find("blas") != std::string::npos) return path;
  }
  return "unknown";
}

MatmulRate measure_matmul(int64_t n, double min_seconds) {
  torch::NoGradGuard no_grad;
  const auto a = torch::randn({n, n});
  const auto b = torch::randn({n, n});
  auto c = torch::mm(a, b);  // warmup: thread pool start, page faults
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  int64_t reps = 0;
  double elapsed = 0.0;
  do {
    c = torch::mm(a, b);
    ++reps;
    elapsed = std::chrono::duration<double>(clock::now() - start).count();
  } while (elapsed < min_seconds);
  MatmulRate rate;
  rate.n = n;
  rate.threads = at::get_num_threads();
  rate.seconds_per_matmul = elapsed / double(reps);
  rate.gflops = 2.0 * double(n) * double(n) * double(n) / rate.seconds_per_matmul * 1e-9;
  return rate;
}

}  // namespace skelmo
