// skelmo_fuzz_seeds OUT CONFIGS: writes each fuzz target's seed corpus, OUT/<target>/, with the
// project's own writers, so the fuzzers start from files SkelMo itself accepts. CONFIGS is the
// configs/ folder: every YAML there, resolved (no `extends:`, which would not resolve from the
// corpus), and as written.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "skelmo/asset/bvh.h"
#include "skelmo/asset/gltf_build.h"
#include "skelmo/core/config_io.h"
#include "skelmo/core/tensor_file.h"
#include "skelmo/data/dataset.h"
#include "skelmo/zeroad/dds.h"
#include "skelmo/zeroad/formats.h"
#include "skelmo/zoo/character.h"
#include "tests/gltf_builder.h"

namespace fs = std::filesystem;
using namespace skelmo;

namespace {

void put(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary).write(bytes.data(), bytes.size());
}

// The GLB, and the same as .gltf text with its binary chunk as a data URI.
void gltf_seeds(const fs::path& dir, const zoo::Character& worm, const Motion& motion) {
  const auto glb = build_glb("worm", worm.skeleton, worm.mesh, {{"wave", motion}});
  put(dir, "worm.glb", std::string(glb.begin(), glb.end()));
  auto u32 = [&](size_t at) {
    return uint32_t(glb[at]) | uint32_t(glb[at + 1]) << 8 | uint32_t(glb[at + 2]) << 16 |
           uint32_t(glb[at + 3]) << 24;
  };
  const uint32_t json_size = u32(12);
  nlohmann::json doc = nlohmann::json::parse(glb.begin() + 20, glb.begin() + 20 + json_size);
  const size_t bin = 20 + json_size;
  const std::vector<unsigned char> bytes(glb.begin() + bin + 8, glb.begin() + bin + 8 + u32(bin));
  doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + test::base64(bytes);
  put(dir, "worm.gltf", doc.dump());
}

void zeroad_seeds(const fs::path& out) {
  zeroad::Pmd pmd;
  for (int v = 0; v < 3; ++v) {
    zeroad::PmdVertex vertex;
    vertex.position = Eigen::Vector3f(float(v), float(v % 2), 0);
    vertex.normal = Eigen::Vector3f(0, 0, 1);
    vertex.uv = Eigen::Vector2f(0.5f * v, 0.25f);
    vertex.bones[0] = uint8_t(v % 2);
    vertex.weights[0] = 1;
    pmd.vertices.push_back(vertex);
  }
  pmd.faces.push_back({0, 1, 2});
  pmd.rest.resize(2);
  pmd.rest[1].translation = Eigen::Vector3f(0, 1, 0);
  pmd.props.push_back({"prop-head", zeroad::BoneState(), 1});
  put(out / "pmd", "tri.pmd", zeroad::write_pmd(pmd));
  zeroad::Psa psa;
  psa.name = "wiggle";
  psa.bones = 2;
  psa.frames = 3;
  psa.states.resize(6);
  psa.states[3].rotation = Eigen::Quaternionf(Eigen::AngleAxisf(0.3f, Eigen::Vector3f::UnitZ()));
  put(out / "psa", "wiggle.psa", zeroad::write_psa(psa));
  cv::Mat image(8, 12, CV_8UC3, cv::Scalar(10, 200, 90));
  image(cv::Rect(0, 0, 4, 4)).setTo(cv::Scalar(250, 0, 0));
  put(out / "dds", "dxt1.dds", zeroad::write_dds(image, false));
  put(out / "dds", "dxt5.dds", zeroad::write_dds(image, true));
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A shard of two samples (the second with tracks and roots) as `skelmo dataset build` writes it,
// and a tensor file of every dtype.
void tensor_seeds(const fs::path& out, const zoo::Character& worm, const Motion& motion) {
  std::vector<data::Sample> samples(2);
  for (int slot = 0; slot < 2; ++slot) {
    data::Sample& s = samples[slot];
    s.info.id = "zoo-" + std::to_string(slot);
    s.info.slot = slot;
    data::add_rest(s, worm.skeleton, worm.mesh, {1, 16, 8, 80, 255}, 1);
    data::add_motion(s, worm.skeleton, motion);
    data::add_video(s, std::vector<cv::Mat>(size_t(motion.frames),
                                            cv::Mat(16, 16, CV_8UC3, cv::Scalar(9, 99, 199))));
    s.camera = nlohmann::json::object();
    s.render = {{"background", "plain"}};
    if (slot == 1) {
      s.tracks.assign(size_t(motion.frames * s.num_joints() * 3), 1.5f);
      s.roots.assign(size_t(motion.frames * 12), 0.0f);
    }
  }
  const std::string shard = (out / "shard.tmp").string();
  data::write_shard(shard, samples);
  put(out / "dataset_shard", "shard-00000.safetensors", file_bytes(shard));
  std::map<std::string, RawTensor> tensors;
  tensors["f32"] = RawTensor::of(DType::F32, {2, 2}, std::vector<float>{1, 2, 3, 4});
  tensors["f64"] = RawTensor::of(DType::F64, {1}, std::vector<double>{0.5});
  tensors["i64"] = RawTensor::of(DType::I64, {3}, std::vector<int64_t>{-1, 0, 1});
  tensors["u8"] = RawTensor::of(DType::U8, {0}, std::vector<uint8_t>{});
  tensors["bf16"] = RawTensor::of(DType::BF16, {2}, std::vector<uint16_t>{0x3f80, 0x4000});
  tensors["bool"] = RawTensor::of(DType::BOOL, {}, std::vector<uint8_t>{1});
  write_tensor_file(shard, tensors, {{"format", "pt"}});
  put(out / "tensor_file", "dtypes.safetensors", file_bytes(shard));
  put(out / "tensor_file", "shard-00000.safetensors",
      file_bytes((out / "dataset_shard" / "shard-00000.safetensors").string()));
  fs::remove(shard);
}

// Each config as written and resolved; one with overrides after NULs (fuzz_config.cpp).
void config_seeds(const fs::path& dir, const fs::path& configs) {
  for (const auto& entry : fs::recursive_directory_iterator(configs)) {
    if (entry.path().extension() != ".yaml") continue;
    const std::string name = fs::relative(entry.path(), configs).string();
    std::string flat = name;
    for (char& c : flat) c = c == '/' ? '_' : c;
    put(dir, flat, file_bytes(entry.path().string()));
    put(dir, "resolved_" + flat, dump_config(load_config({entry.path().string()}).config));
  }
  put(dir, "overrides.yaml",
      std::string("train:\n  lr: 0.001\n") + '\0' + "model.blocks=2" + '\0' + "data.fps=12");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: skelmo_fuzz_seeds OUT CONFIGS\n");
    return 2;
  }
  try {
    const fs::path out = argv[1];
    const zoo::Character worm = zoo::worm(3, 24);
    const Motion motion = zoo::wave_motion(worm.skeleton, 3, 24);
    gltf_seeds(out / "gltf", worm, motion);
    put(out / "bvh", "worm.bvh", bvh_text(worm.skeleton, motion));
    zeroad_seeds(out);
    tensor_seeds(out, worm, motion);
    config_seeds(out / "config", argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skelmo_fuzz_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
