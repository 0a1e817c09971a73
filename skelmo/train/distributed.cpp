#include "skelmo/train/distributed.h"

#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#ifdef USE_C10D_NCCL  // defined by LibTorch builds with NCCL (CUDA)
#include <torch/csrc/distributed/c10d/ProcessGroupNCCL.hpp>
#endif

#include <chrono>
#include <csignal>
#include <cstdlib>

#include "skelmo/core/error.h"
#include "skelmo/core/log.h"

namespace skelmo::train {
namespace {

std::string first_line(const std::string& text) {
  return text.substr(0, text.find('\n'));
}

// An integer environment variable, `fallback` when unset; InputError when malformed.
int env_int(const char* name, int fallback) {
  const char* text = std::getenv(name);
  if (text == nullptr || *text == '\0') return fallback;
  char* end = nullptr;
  const long value = std::strtol(text, &end, 10);
  if (*end != '\0' || value < 0 || value > 1 << 30)
    throw InputError(std::string("environment variable ") + name + "='" + text +
                     "' is not a non-negative integer");
  return int(value);
}

std::string env_text(const char* name, const std::string& fallback) {
  const char* text = std::getenv(name);
  return text == nullptr || *text == '\0' ? fallback : std::string(text);
}

bool is_loopback(const std::string& addr) {
  return addr == "localhost" || addr.rfind("127.", 0) == 0 || addr == "::1";
}

}  // namespace

DistributedEnv DistributedEnv::from_environment() {
  DistributedEnv env;
  env.world_size = env_int("WORLD_SIZE", 1);
  if (env.world_size < 1) throw InputError("environment variable WORLD_SIZE must be >= 1");
  if (env.world_size == 1) return env;
  if (std::getenv("RANK") == nullptr)
    throw InputError("WORLD_SIZE=" + std::to_string(env.world_size) +
                     " but RANK is not set (start the processes with "
                     "scripts/train_distributed.sh)");
  env.rank = env_int("RANK", 0);
  if (env.rank >= env.world_size)
    throw InputError("environment variable RANK=" + std::to_string(env.rank) +
                     " must be below WORLD_SIZE=" + std::to_string(env.world_size));
  env.local_rank = env_int("LOCAL_RANK", env.rank);
  env.local_world_size = env_int("LOCAL_WORLD_SIZE", env.world_size);
  if (std::getenv("MASTER_ADDR") == nullptr || std::getenv("MASTER_PORT") == nullptr)
    throw InputError("WORLD_SIZE=" + std::to_string(env.world_size) +
                     " needs MASTER_ADDR and MASTER_PORT (scripts/train_distributed.sh sets them)");
  env.master_addr = env_text("MASTER_ADDR", env.master_addr);
  env.master_port = env_int("MASTER_PORT", env.master_port);
  if (env.master_port < 1 || env.master_port > 65535)
    throw InputError("environment variable MASTER_PORT=" + std::to_string(env.master_port) +
                     " must be in [1, 65535]");
  env.agent_store = env_text("TORCHELASTIC_USE_AGENT_STORE", "") == "True";
  env.restart_count = env_int("TORCHELASTIC_RESTART_COUNT", 0);
  return env;
}

std::pair<int64_t, int64_t> rank_slice(int64_t size, int rank, int world_size) {
  return {size * rank / world_size, size * (rank + 1) / world_size};
}

struct Distributed::Impl {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> gloo;
#ifdef USE_C10D_NCCL
  c10::intrusive_ptr<c10d::ProcessGroupNCCL> nccl;
#endif
  std::chrono::milliseconds timeout{0};

  template <class Call>
  void run(const Call& call, bool cuda, const std::string& operation, const std::string& what,
           int rank, int world) {
    try {
      c10::intrusive_ptr<c10d::Work> work;
#ifdef USE_C10D_NCCL
      if (nccl && cuda) work = call(*nccl);
#else
      (void)cuda;
#endif
      if (!work) work = call(*gloo);
      work->wait(timeout);
    } catch (const std::exception& e) {
      throw Error("distributed: rank " + std::to_string(rank) + " of " + std::to_string(world) +
                  ": " + operation + " of " + what + " failed (a peer process died, stalled or " +
                  "was stopped; timeout " + std::to_string(timeout.count() / 1000) +
                  " s): " + first_line(e.what()));
    }
  }
};

Distributed::Distributed(const DistributedEnv& env, double timeout_s, c10::Device device)
    : env_(env),
      device_(device.is_cuda() ? c10::Device(c10::kCUDA, c10::DeviceIndex(env.local_rank))
                               : device) {
  if (env.world_size == 1) return;
  // A write to the socket of a peer that died would otherwise end this process by SIGPIPE
  // (exit 141, no message); ignored, the write fails and Gloo throws, which says what happened.
  std::signal(SIGPIPE, SIG_IGN);
  impl_ = std::make_unique<Impl>();
  impl_->timeout = std::chrono::milliseconds(int64_t(timeout_s * 1000.0));
  const std::string where = env.master_addr + ":" + std::to_string(env.master_port);
  auto logger = log::get("dist");
  logger->info("rank {} of {} joining through {} ({})", env.rank, env.world_size, where,
               device.is_cuda() ? "NCCL" : "Gloo");
  try {
    c10d::TCPStoreOptions options;
    options.port = uint16_t(env.master_port);
    options.isServer = env.rank == 0 && !env.agent_store;
    options.numWorkers = size_t(env.world_size);
    // Every rank, as torch.distributed does: with it off on the clients, LibTorch 1.13's Gloo
    // rendezvous through the store timed out here.
    options.waitWorkers = true;
    options.timeout = impl_->timeout;
    auto tcp = c10::make_intrusive<c10d::TCPStore>(env.master_addr, options);
    impl_->store = c10::make_intrusive<c10d::PrefixStore>(
        env.agent_store ? "/worker/attempt_" + std::to_string(env.restart_count) : "skelmo", tcp);
#ifdef USE_C10D_NCCL
    if (device.is_cuda()) {
      auto nccl_options = c10d::ProcessGroupNCCL::Options::create();
      nccl_options->timeout = impl_->timeout;
      impl_->nccl = c10::make_intrusive<c10d::ProcessGroupNCCL>(impl_->store, env.rank,
                                                                env.world_size, nccl_options);
    }
#endif
    // Gloo is always there: the NCCL group (when any) handles CUDA tensors, Gloo the rest.
    auto gloo_options = c10d::ProcessGroupGloo::Options::create(impl_->timeout);
    const char* interface = std::getenv("GLOO_SOCKET_IFNAME");
    if (interface != nullptr && *interface != '\0')
      gloo_options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(interface));
    else if (is_loopback(env.master_addr))
      gloo_options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
    else
      gloo_options->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
    impl_->gloo = c10::make_intrusive<c10d::ProcessGroupGloo>(
        c10::make_intrusive<c10d::PrefixStore>("gloo", impl_->store), env.rank, env.world_size,
        gloo_options);
  } catch (const std::exception& e) {
    throw Error("distributed: rank " + std::to_string(env.rank) + " of " +
                std::to_string(env.world_size) + " could not join the group at " + where +
                " within " + std::to_string(int64_t(timeout_s)) +
                " s (are all processes started, with the same MASTER_ADDR, MASTER_PORT and " +
                "WORLD_SIZE?): " + first_line(e.what()));
  }
  logger->info("rank {} of {} joined", env.rank, env.world_size);
}

Distributed::~Distributed() = default;

void Distributed::all_reduce_sum(torch::Tensor& tensor, const std::string& what) {
  if (!impl_) return;
  impl_->run(
      [&](auto& group) {
        std::vector<at::Tensor> tensors{tensor};
        return group.allreduce(tensors, c10d::AllreduceOptions());
      },
      tensor.is_cuda(), "all-reduce", what, env_.rank, env_.world_size);
}

void Distributed::broadcast(torch::Tensor& tensor, int root, const std::string& what) {
  if (!impl_) return;
  impl_->run(
      [&](auto& group) {
        std::vector<at::Tensor> tensors{tensor};
        c10d::BroadcastOptions options;
        options.rootRank = root;
        return group.broadcast(tensors, options);
      },
      tensor.is_cuda(), "broadcast", what, env_.rank, env_.world_size);
}

}  // namespace skelmo::train
