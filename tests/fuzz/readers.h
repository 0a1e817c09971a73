#pragma once
// The project reader each fuzz target feeds, by target name: the fuzz targets (fuzz_<name>.cpp)
// and the regression test (tests/test_fuzz_regressions.cpp) call the same code. Each throws
// skelmo::Error (InputError, ConfigError) to refuse bad bytes; anything else is a finding.
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "skelmo/asset/bvh.h"
#include "skelmo/asset/gltf_import.h"
#include "skelmo/core/config_io.h"
#include "skelmo/core/error.h"
#include "skelmo/core/tensor_file.h"
#include "skelmo/data/dataset.h"
#include "skelmo/zeroad/dds.h"
#include "skelmo/zeroad/formats.h"

namespace skelmo::fuzz {

// A folder of this process's own, made once and reused (the readers that take a path get their
// input there), so a process's inputs never meet another's. Removed at exit; a crash leaves it
// (the input is in libFuzzer's artifact anyway).
struct ScratchDir {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("skelmo-fuzz-" + std::to_string(getpid()));
  ScratchDir() { std::filesystem::create_directories(path); }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
};
inline const std::filesystem::path& scratch_dir() {
  static const ScratchDir dir;
  return dir.path;
}

// Writes `bytes` to `name` in the scratch folder, replacing what was there; returns its path.
inline std::string write_input(const std::string& name, const std::string& bytes) {
  const std::string path = (scratch_dir() / name).string();
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), bytes.size());
  return path;
}

// BVH text (asset/bvh.h: the subset SkelMo writes) -> joints and positions by FK.
inline void read_bvh(const std::string& bytes) {
  read_bvh_text(bytes, "fuzz.bvh");
}

// A config as `-c FILE --set ...` gives it (core/config_io.h): the bytes up to the first NUL are
// the YAML file, each further NUL-separated part one `--set section.key=value` text.
inline void read_config(const std::string& bytes) {
  size_t end = bytes.find('\0');
  const std::string path = write_input("input.yaml", bytes.substr(0, end));
  std::vector<std::string> overrides;
  while (end != std::string::npos) {
    const size_t next = bytes.find('\0', end + 1);
    overrides.push_back(bytes.substr(end + 1, next == std::string::npos ? next : next - end - 1));
    end = next;
  }
  load_config({path}, overrides);
}

// A dataset shard (data/dataset.h): its sample records (SampleInfo JSON in the metadata) and
// every sample, as the loader reads them.
inline void read_dataset_shard(const std::string& bytes) {
  const TensorFileHeader header = read_tensor_header(write_input("shard-00000.safetensors", bytes));
  const auto infos = data::read_shard_infos(header);
  for (size_t slot = 0; slot < infos.size(); ++slot) data::read_sample(header, int(slot));
}

// A glTF asset (asset/gltf_import.h): bytes that start with the GLB magic are a .glb, others a
// .gltf (JSON text).
inline void read_gltf(const std::string& bytes) {
  const bool glb = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  import_gltf(write_input(glb ? "input.glb" : "input.gltf", bytes));
}

// The game 0 A.D.'s textures (zeroad/dds.h), meshes and animations (zeroad/formats.h).
inline void read_dds(const std::string& bytes) {
  zeroad::read_dds(bytes, "fuzz.dds");
}
inline void read_pmd(const std::string& bytes) {
  zeroad::read_pmd(bytes, "fuzz.pmd");
}
inline void read_psa(const std::string& bytes) {
  zeroad::read_psa(bytes, "fuzz.psa");
}

// A safetensors-layout file (core/tensor_file.h), the model weights' and dataset shards' reader:
// the header, then every tensor at its offset.
inline void read_tensor_file(const std::string& bytes) {
  std::map<std::string, std::string> metadata;
  skelmo::read_tensor_file(write_input("input.safetensors", bytes), &metadata);
}

using Reader = void (*)(const std::string& bytes);
inline const std::map<std::string, Reader>& readers() {
  static const std::map<std::string, Reader> all = {{"bvh", read_bvh},
                                                    {"config", read_config},
                                                    {"dataset_shard", read_dataset_shard},
                                                    {"dds", read_dds},
                                                    {"gltf", read_gltf},
                                                    {"pmd", read_pmd},
                                                    {"psa", read_psa},
                                                    {"tensor_file", read_tensor_file}};
  return all;
}

}  // namespace skelmo::fuzz
