#pragma once
// The machine a program runs on: threads, compute device, BLAS, and its measured matmul peak
// (the reference for the FLOP rates the benchmarks report).
#include <c10/core/Device.h>

#include <cstdint>
#include <string>

#include "skelmo/core/config.h"

namespace skelmo {

// Keeps freed memory in the process for reuse (glibc: no mmap for large blocks, no trimming of the
// heap's free top), instead of handing it back to the kernel and page-faulting it in again on the
// next allocation. Tensors of tens of MB are allocated and freed many times per training step;
// each page fault costs microseconds on these virtual machines, and a configs/small.yaml step
// spent more than half its time in them (2.4 s against 0.93 s, experiments/benchmark-speed). The
// process keeps its peak memory. Call first in main(), before any thread starts.
void keep_freed_memory();

// Sets torch's intra-op (and OpenBLAS-OpenMP) threads; 0 = all cores. Returns the count used.
int configure_threads(int64_t requested);

// auto -> cuda when this LibTorch has CUDA and a GPU is visible, else cpu.
// Throws InputError for `cuda` when there is none.
c10::Device resolve_device(Device device);

// The BLAS shared library this process loaded (from /proc/self/maps), or "unknown".
std::string blas_library();

struct MatmulRate {
  int64_t n = 0;
  int threads = 0;
  double gflops = 0.0, seconds_per_matmul = 0.0;
};

// float32 [n, n] x [n, n] on the CPU, repeated for at least `min_seconds` after a warmup.
MatmulRate measure_matmul(int64_t n, double min_seconds);

}  // namespace skelmo
