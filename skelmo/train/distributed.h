#pragma once
// Data-parallel training over torch's c10d: Gloo on CPU, NCCL when this LibTorch has it and the
// model runs on CUDA. Processes are started by a launcher (scripts/train_distributed.sh, torchrun)
// that sets RANK, WORLD_SIZE, LOCAL_RANK, MASTER_ADDR and MASTER_PORT; without WORLD_SIZE (or
// with 1) the process trains alone and every collective is a no-op. Every collective waits at most
// the timeout, so a peer that died or hangs turns into an Error naming the operation, not a hang.
#include <torch/torch.h>

#include <memory>
#include <string>

namespace skelmo::train {

struct DistributedEnv {
  int rank = 0, world_size = 1, local_rank = 0, local_world_size = 1;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  // torchrun's agent hosts the store on MASTER_PORT (TORCHELASTIC_USE_AGENT_STORE=True): every
  // rank is then a client, under the prefix "/worker/attempt_<TORCHELASTIC_RESTART_COUNT>".
  bool agent_store = false;
  int restart_count = 0;

  // Reads the launcher's variables; throws InputError naming a malformed or inconsistent one.
  static DistributedEnv from_environment();
};

class Distributed {
 public:
  // World size 1: no process group. Otherwise joins the group (rendezvous through a TCPStore at
  // MASTER_ADDR:MASTER_PORT) within `timeout_s`, or throws Error. `device`: where the model runs
  // (run.device resolved); a CUDA device becomes cuda:LOCAL_RANK, one GPU per process.
  Distributed(const DistributedEnv& env, double timeout_s, c10::Device device);
  ~Distributed();
  Distributed(const Distributed&) = delete;
  Distributed& operator=(const Distributed&) = delete;

  int rank() const { return env_.rank; }
  int world_size() const { return env_.world_size; }
  bool is_main() const { return env_.rank == 0; }
  const DistributedEnv& env() const { return env_; }
  c10::Device device() const { return device_; }

  // In place, over all ranks; `what` names the operation in errors ("gradients at step 12").
  void all_reduce_sum(torch::Tensor& tensor, const std::string& what);
  void broadcast(torch::Tensor& tensor, int root, const std::string& what);

 private:
  struct Impl;
  DistributedEnv env_;
  c10::Device device_;
  std::unique_ptr<Impl> impl_;
};

// The samples [begin, end) of a global batch of `size` that `rank` of `world_size` takes.
std::pair<int64_t, int64_t> rank_slice(int64_t size, int rank, int world_size);

}  // namespace skelmo::train
