// The dataset format, the builder (splits, determinism, resume) and the loader (padding, masks,
// order, augmentation).
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <set>

#include "fixtures.h"
#include "helpers.h"
#include "skelmo/asset/gltf_build.h"
#include "skelmo/asset/gltf_export.h"
#include "skelmo/core/config_io.h"
#include "skelmo/core/error.h"
#include "skelmo/core/tensor_file.h"
#include "skelmo/data/build.h"
#include "skelmo/data/loader.h"
#include "skelmo/data/proportions.h"
#include "skelmo/data/real_source.h"
#include "skelmo/fit/tracks.h"
#include "skelmo/model/representation.h"
#include "skelmo/model/video.h"
#include "skelmo/zoo/character.h"
#include "skelmo/zoo/motion.h"

using namespace skelmo;
using namespace skelmo::data;
namespace fs = std::filesystem;

namespace {

// A build of `count` zoo samples (and the assets in `assets`) into `out`, one process.
BuildOptions zoo_build(const std::string& out, int64_t count, const std::string& assets = "") {
  BuildOptions options;
  options.out = out;
  options.count = count;
  options.assets = assets;
  return options;
}

Config small_data_config() {
  Config config = load_config({"configs/ci.yaml"}).config;
  config.data.shard_size = 4;
  config.data.max_joints = 64;
  config.data.val_fraction = 0.2;
  return config;
}

// small_data_config reading the snakes test::write_import writes into `dir`: species boa for test,
// cobra for val, every other character for train.
Config snake_species_config(const test::TempDir& dir) {
  Config config = small_data_config();
  config.data.real_root = dir.path("import");
  config.data.real_test_species = {"boa"};
  config.data.real_val_species = {"cobra"};
  config.data.real_test_fraction = 0;
  config.data.val_fraction = 0;
  return config;
}

// Sample 2 of a 4-sample zoo build at 12 frames of 64 px into `dir`, the config it was built with.
std::pair<Sample, Config> twelve_frame_sample(const test::TempDir& dir) {
  Config config = small_data_config();
  config.data.frames = 12;
  config.data.image_size = 64;
  build_dataset(config, zoo_build(dir.path("ds"), 4));
  return {Dataset::open(dir.path("ds"))->read(2), config};
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST_CASE("tensor files round trip and reject damaged headers", "[data]") {
  test::TempDir dir;
  const std::string path = dir.path("t.safetensors");
  std::map<std::string, RawTensor> tensors;
  tensors["a"] = RawTensor::of(DType::F32, {2, 3}, std::vector<float>{1, 2, 3, 4, 5, 6});
  tensors["b"] = RawTensor::of(DType::U8, {0}, std::vector<uint8_t>{});
  tensors["c"] = RawTensor::of(DType::I64, {1}, std::vector<int64_t>{-7});
  write_tensor_file(path, tensors, {{"k", "v"}});
  std::map<std::string, std::string> metadata;
  const auto back = read_tensor_file(path, &metadata);
  CHECK(metadata.at("k") == "v");
  CHECK(back.at("a").values<float>() == std::vector<float>{1, 2, 3, 4, 5, 6});
  CHECK(back.at("a").shape == std::vector<int64_t>{2, 3});
  CHECK(back.at("b").numel() == 0);
  CHECK(back.at("c").values<int64_t>() == std::vector<int64_t>{-7});
  CHECK_THROWS_AS(RawTensor::of(DType::F32, {4}, std::vector<float>{1, 2}), Error);

  std::string text = bytes_of(path);
  std::ofstream(dir.path("short.safetensors"), std::ios::binary) << text.substr(0, text.size() - 4);
  CHECK_THROWS_WITH(read_tensor_file(dir.path("short.safetensors"), nullptr),
                    Catch::Contains("data_offsets outside"));
  // A dimension or offset that is not a whole number (nlohmann casts a float to int64 without a
  // check, undefined behaviour: found by fuzz_tensor_file).
  for (const std::string& bad :
       {std::string(R"("shape":[5e123],"data_offsets":[0,4])"),
        std::string(R"("shape":[1],"data_offsets":[0,4.5])"),
        std::string(R"("shape":[-9223372036854775809],"data_offsets":[0,4])")}) {
    const std::string header = R"({"a":{"dtype":"F32",)" + bad + "}}";
    std::string file(8, '\0');
    for (int i = 0; i < 8; ++i) file[size_t(i)] = char((uint64_t(header.size()) >> (8 * i)) & 0xff);
    std::ofstream(dir.path("float.safetensors"), std::ios::binary) << file << header << "abcd";
    CHECK_THROWS_WITH(read_tensor_header(dir.path("float.safetensors")),
                      Catch::Contains("float.safetensors: tensor 'a'") &&
                          Catch::Contains("is not a whole number"));
  }
  std::ofstream(dir.path("tiny.safetensors"), std::ios::binary) << "abc";
  CHECK_THROWS_AS(read_tensor_header(dir.path("tiny.safetensors")), InputError);

  // Each tensor carries its CRC-32: one flipped bit in the data is refused, naming the tensor;
  // the header of the damaged file still reads, and so do the tensors the bit missed.
  CHECK(read_tensor_header(path).checksummed);
  std::string flipped = text;
  flipped[flipped.size() - 8 - 1] ^= 0x10;  // inside "a" (c's 8 bytes come last)
  std::ofstream(dir.path("flipped.safetensors"), std::ios::binary) << flipped;
  const TensorFileHeader header = read_tensor_header(dir.path("flipped.safetensors"));
  CHECK_THROWS_WITH(read_tensor(header, "a"), Catch::Contains("flipped.safetensors") &&
                                                  Catch::Contains("tensor 'a'") &&
                                                  Catch::Contains("CRC-32"));
  CHECK(read_tensor(header, "c").values<int64_t>() == std::vector<int64_t>{-7});
  // The metadata key "crc32" is the checksums' own.
  CHECK_THROWS_AS(write_tensor_file(dir.path("x"), tensors, {{"crc32", "{}"}}), Error);
}

TEST_CASE("dataset build: splits, records, determinism and the format round trip", "[data]") {
  test::TempDir dir;
  const Config config = small_data_config();
  BuildOptions options = zoo_build(dir.path("a"), 20);
  const BuildReport report = build_dataset(config, options);
  CHECK(report.complete);
  CHECK(report.samples == 20);
  CHECK(report.shards_built == 5);
  const auto dataset = Dataset::open(dir.path("a"));
  REQUIRE(dataset->samples().size() == 20);

  std::set<std::string> train_families;
  for (int64_t i = 0; i < 20; ++i) {
    const SampleInfo& info = dataset->samples()[size_t(i)];
    if (info.category == "spider" || info.category == "fish")
      CHECK((info.split == Split::test && info.split_reason == "unseen_family"));
    else if (info.category == "insect")
      CHECK((info.split == Split::val && info.split_reason == "unseen_family"));
    else if (info.motion == "jump")
      CHECK((info.split == Split::test && info.split_reason == "unseen_motion"));
    if (info.split == Split::train) train_families.insert(info.category);

    const Sample s = dataset->read(i);
    const int J = s.num_joints(), L = s.num_frames(), V = s.num_vertices();
    CHECK(s.info.id == info.id);
    CHECK(J == info.joints);
    CHECK(L == config.data.frames);
    CHECK(s.num_views() == config.data.views);
    CHECK(V == config.data.vertex_samples);
    CHECK(s.positions.size() == size_t(L * J * 3));
    CHECK(s.rotations.size() == size_t(L * J * 4));
    CHECK(s.names.size() == size_t(J));
    for (int v = 0; v < V; ++v) {
      float sum = 0;
      for (int k = 0; k < s.influences; ++k) sum += s.skin_weights[size_t(v * s.influences + k)];
      CHECK(sum == Approx(1.0f).margin(1e-5));
    }
    const cv::Mat frame = decode_image(s.video.front(), s.info.id);
    CHECK(frame.rows == config.data.image_size);
  }
  CHECK(train_families.count("spider") == 0);
  CHECK(train_families.count("insect") == 0);
  CHECK(train_families.size() >= 5);

  // The same seed builds the same bytes; another seed other samples.
  build_dataset(config, zoo_build(dir.path("b"), 20));
  for (int s = 0; s < 5; ++s)
    CHECK(bytes_of(shard_path(dir.path("a"), s)) == bytes_of(shard_path(dir.path("b"), s)));
  Config other = config;
  other.run.seed = 1;
  build_dataset(other, zoo_build(dir.path("c"), 4));
  CHECK(bytes_of(shard_path(dir.path("a"), 0)) != bytes_of(shard_path(dir.path("c"), 0)));

  // Another build into the same folder with other settings is refused, naming the key.
  Config frames = config;
  frames.data.frames = 6;
  CHECK_THROWS_WITH(build_dataset(frames, zoo_build(dir.path("a"), 20)),
                    Catch::Contains("frames") && Catch::Contains("dataset was built with"));

  // A dataset of another format version (2: the framing before format 3) is refused, naming
  // the file and the field, not read with videos framed another way.
  const std::string info = (fs::path(dir.path("b")) / "dataset.json").string();
  auto old_info = nlohmann::json::parse(bytes_of(info));
  old_info["version"] = 2;
  std::ofstream(info) << old_info.dump();
  CHECK_THROWS_AS(Dataset::open(dir.path("b")), InputError);
  CHECK_THROWS_WITH(Dataset::open(dir.path("b")),
                    Catch::Contains("dataset.json: version: 2") && Catch::Contains("rebuild it"));
}

TEST_CASE("dataset build: a random view turns the motion and moves the camera; share 0 none",
          "[data]") {
  test::TempDir dir;
  Config config = small_data_config();
  config.data.frames = 12;
  config.data.image_size = 64;
  build_dataset(config, zoo_build(dir.path("front"), 6));
  config.data.view_share = 1;
  config.data.view_max_elevation = 30;
  config.data.view_max_framing = 4;
  build_dataset(config, zoo_build(dir.path("views"), 6));
  const auto front = Dataset::open(dir.path("front")), views = Dataset::open(dir.path("views"));
  std::set<int> quadrants;
  for (int64_t i = 0; i < 6; ++i) {
    const Sample a = front->read(i), b = views->read(i);
    INFO(a.info.id);
    CHECK_FALSE(a.render.contains("heading_degrees"));
    const float heading = b.render.at("heading_degrees").get<float>();
    const float elevation = b.render.at("elevation_degrees").get<float>();
    const float framing = b.render.at("framing").get<float>();
    CHECK((heading >= -180 && heading <= 180));
    CHECK((elevation >= 0 && elevation <= 30));
    CHECK((framing >= 0.9f && framing <= 4.0f));
    quadrants.insert(int(std::floor((heading + 180) / 90)));
    // Which way the body faces in frame 0, as the model is given it.
    CHECK(a.start_heading == 0.0f);
    CHECK(b.start_heading == Approx(heading * M_PI / 180).margin(1e-6));
    const Batch batch = collate({b}, BatchOptions::from(config.data), {1});
    CHECK(batch.inputs.start_heading[0].item<float>() == Approx(b.start_heading));
    // data.heading_error: told a heading a silhouette cannot tell from the truth (mirrored, or
    // the back for the front), the true motion kept; every seed one of the two, both seen.
    BatchOptions mistaken = BatchOptions::training(config.data);
    mistaken.heading_error = 1;
    mistaken.random_crop = false;
    std::set<int> kinds;
    for (uint64_t seed = 1; seed <= 8; ++seed) {
      const Batch told = collate({b}, mistaken, {seed});
      const double h = b.start_heading, t = told.inputs.start_heading[0].item<float>();
      const bool mirrored = std::abs(t + h) < 1e-5;
      const bool back = std::abs(std::remainder(t - (M_PI - h), 2 * M_PI)) < 1e-5;
      CHECK((mirrored || back));
      kinds.insert(mirrored ? 0 : 1);
      CHECK(torch::equal(told.motion, batch.motion));
    }
    CHECK(kinds.size() == 2);
    // The same character and motion, turned about the vertical (x' = x cos + z sin) ...
    REQUIRE(a.positions.size() == b.positions.size());
    const float c = std::cos(heading * float(M_PI) / 180),
                s = std::sin(heading * float(M_PI) / 180);
    float worst = 0;
    for (size_t p = 0; p < a.positions.size(); p += 3) {
      const float x = a.positions[p], y = a.positions[p + 1], z = a.positions[p + 2];
      worst = std::max({worst, std::abs(b.positions[p] - (x * c + z * s)),
                        std::abs(b.positions[p + 1] - y),
                        std::abs(b.positions[p + 2] - (z * c - x * s))});
    }
    CHECK(worst < 1e-4f);
    CHECK(a.rest == b.rest);
    // ... seen from a camera raised by the elevation, looking at the origin.
    const auto eye = b.camera.at("position").get<std::vector<float>>();
    const float height = b.render.at("height").get<float>(),
                distance = b.render.at("distance").get<float>();
    const float e = elevation * float(M_PI) / 180;
    CHECK(eye[1] == Approx(height + distance * std::sin(e)).margin(1e-4));
    CHECK(eye[2] == Approx(distance * std::cos(e)).margin(1e-4));
  }
  CHECK(quadrants.size() >= 2);  // the whole circle, not a narrow range
}

TEST_CASE("an interrupted dataset build resumes without redoing finished shards", "[data]") {
  test::TempDir dir;
  const Config config = small_data_config();
  const std::string full = dir.path("full"), cut = dir.path("cut");
  build_dataset(config, zoo_build(full, 12));
  // Another process built shard 1 of 3 only (--shard 1/3): no manifest yet.
  BuildOptions shard = zoo_build(cut, 12);
  shard.shard_index = 1;
  shard.shard_count = 3;
  BuildReport report = build_dataset(config, shard);
  CHECK_FALSE(report.complete);
  CHECK_FALSE(fs::exists(cut + "/manifest.json"));
  CHECK_THROWS_WITH(Dataset::open(cut), Catch::Contains("unfinished"));
  // An interrupted write leaves a temporary file and a truncated shard 0 (not renamed into place
  // by a correct build, but a crash of the disk or a copy could).
  const std::string shard0 = shard_path(cut, 0);
  std::ofstream(shard0, std::ios::binary) << bytes_of(shard_path(full, 0)).substr(0, 100);
  report = build_dataset(config, zoo_build(cut, 12));
  CHECK(report.complete);
  CHECK(report.shards_skipped == 1);
  CHECK(report.shards_built == 2);
  for (int s = 0; s < 3; ++s) CHECK(bytes_of(shard_path(full, s)) == bytes_of(shard_path(cut, s)));
  CHECK(bytes_of(full + "/manifest.json") == bytes_of(cut + "/manifest.json"));
  report = build_dataset(config, zoo_build(cut, 12));
  CHECK(report.shards_built == 0);
  CHECK(report.shards_skipped == 3);
}

TEST_CASE("dataset build adds real assets and skips files without a rig", "[data]") {
  test::TempDir dir;
  const Config config = small_data_config();
  const zoo::Character c = zoo::make_character(zoo::Family::snake, 3);
  const Motion motion = zoo::make_motion(c, zoo::MotionKind::slither, 3, 30, 24);
  fs::create_directories(dir.path("assets"));
  export_glb(make_asset("snake", c.skeleton, c.mesh), motion, dir.path("assets/snake.glb"), {});
  dir.write("assets/broken.glb", "not a glb");
  const BuildReport report =
      build_dataset(config, zoo_build(dir.path("ds"), 4, dir.path("assets")));
  CHECK(report.assets_skipped == 1);
  const auto dataset = Dataset::open(dir.path("ds"));
  int windows = 0;
  for (const SampleInfo& info : dataset->samples())
    if (info.category == "asset") {
      ++windows;
      CHECK(info.source == dir.path("assets/snake.glb"));
      CHECK(info.frames == std::min<int>(config.data.frames, 30 - info.start_frame));
    }
  CHECK(windows ==
        30 / int(config.data.frames) + (30 % config.data.frames >= config.data.frames / 2));
  CHECK_THROWS_WITH(build_dataset(config, zoo_build(dir.path("ds2"), 4, dir.path("missing"))),
                    Catch::Contains("not a folder"));
}

TEST_CASE("dataset build: imported characters join the zoo, split by species; reserved unread",
          "[data]") {
  test::TempDir dir;
  test::write_import(
      dir, {{"adder", "adder"}, {"boa", "boa"}, {"cobra", "cobra"}, {"giraffe_a", "giraffe"}});
  Config config = snake_species_config(dir);
  const RealSource every = plan_real(config, config.data.real_root);
  CHECK(every.skipped == 1);  // the giraffe: a reserved species
  REQUIRE(every.assets.size() == 3);
  const int per_clip =
      30 / int(config.data.frames) + (30 % config.data.frames >= config.data.frames / 2);
  REQUIRE(int(every.windows.size()) == 3 * per_clip);
  for (const PlanItem& w : every.windows) {
    CHECK(w.info.category == "0ad-snakelike");
    CHECK(w.info.motion == "walk");
    CHECK(w.info.clip == 0);
    CHECK(w.asset >= 0);
    const Split expected = w.info.species == "boa"     ? Split::test
                           : w.info.species == "cobra" ? Split::val
                                                       : Split::train;
    CHECK(w.info.split == expected);
    CHECK(w.info.split_reason == (w.info.species == "adder" ? "seen" : "unseen_species"));
  }
  // Species-balanced draws: each of the three species about a third of 300.
  config.data.real_count = 300;
  std::map<std::string, int> per_species;
  for (const PlanItem& w : plan_real(config, config.data.real_root).windows)
    ++per_species[w.info.species];
  CHECK(per_species.size() == 3);
  for (const auto& [species, n] : per_species) CHECK(std::abs(n - 100) < 30);

  const BuildReport report = build_dataset(config, zoo_build(dir.path("ds"), 4));
  CHECK(report.samples == 4 + 300);
  CHECK(report.assets_skipped == 1);
  int real = 0;
  const auto dataset = Dataset::open(dir.path("ds"));
  for (const SampleInfo& info : dataset->samples())
    if (!info.species.empty()) {
      ++real;
      CHECK_THAT(info.source, Catch::Contains("import/"));
    }
  CHECK(real == 300);
  config.data.real_root = dir.path("nowhere");
  CHECK_THROWS_WITH(plan_real(config, config.data.real_root), Catch::Contains("no index.json"));
}

TEST_CASE("proportioned: bones scaled in mirrored pairs, the skin following, normalized again",
          "[data]") {
  CHECK(unsided_name("Bovidae_FrontCalf_left") == "bovidae frontcalf");
  CHECK(unsided_name("Bovidae_FrontCalf_right") == "bovidae frontcalf");
  CHECK(unsided_name("l_femur") == "femur");
  CHECK(unsided_name("Boar_Hip_Left") == "boar hip");
  CHECK(unsided_name("LeftArm") == "arm");
  CHECK(unsided_name("Bip01 R Thigh") == "bip01 thigh");
  CHECK(unsided_name("leg") == "leg");

  // A root with a left and a right two-bone leg, a vertex at each joint and at each bone's middle,
  // each carried wholly by the bone's upper joint (a leaf carries its own).
  Skeleton skeleton;
  skeleton.names = {"hip", "thigh_L", "shin_L", "thigh_R", "shin_R"};
  skeleton.parents = {-1, 0, 1, 0, 3};
  skeleton.rest_local.resize(5);
  skeleton.rest_local[1].translation = {0.2f, -0.4f, 0};
  skeleton.rest_local[2].translation = {0, -0.3f, 0.1f};
  skeleton.rest_local[3].translation = {-0.2f, -0.4f, 0};
  skeleton.rest_local[4].translation = {0, -0.3f, 0.1f};
  const std::vector<Eigen::Vector3f> joints = skeleton.rest_positions();
  SkinnedMesh mesh;
  auto add = [&](const Eigen::Vector3f& at, int joint) {
    mesh.vertices.push_back(at);
    mesh.add_influences({{joint, 1.0f}});
  };
  for (int j = 0; j < 5; ++j) add(joints[size_t(j)], j);
  for (int j : {1, 3}) {
    add((joints[size_t(j)] + joints[size_t(j) + 1]) / 2, j);  // middle of the thigh's bone
    add(joints[size_t(j) + 1], j);                            // the knee, carried by the thigh
  }
  mesh.faces = {{0, 1, 2}};
  mesh.face_materials = {0};
  mesh.materials.resize(1);
  mesh.bind_to_rest(skeleton.rest_global());
  const Motion motion = test::bend(skeleton, 4);

  const Proportioned same = proportioned(skeleton, mesh, motion, 0, 1);
  CHECK(same.mesh.vertices == mesh.vertices);
  CHECK(same.motion.root_translations == motion.root_translations);

  const float spread = 0.3f;
  int changed = 0;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    const Proportioned p = proportioned(skeleton, mesh, motion, spread, seed);
    const std::vector<Eigen::Vector3f> moved = p.skeleton.rest_positions();
    // Largest side 1 and centred: normalized as imported characters are.
    Eigen::Vector3f lo = p.mesh.vertices[0], hi = lo;
    for (const auto& v : p.mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    CHECK((hi - lo).maxCoeff() == Approx(1.0f).margin(1e-5));
    CHECK(((hi + lo) / 2).norm() < 1e-5f);
    // Each bone's length over its length before: the normalization's scale times the bone's
    // factor, alike on the two sides, any two factors within exp(2 spread) of each other.
    std::vector<float> ratio(5, 0);
    for (int j = 1; j < 5; ++j) {
      const int parent = skeleton.parents[size_t(j)];
      ratio[size_t(j)] = (moved[size_t(j)] - moved[size_t(parent)]).norm() /
                         (joints[size_t(j)] - joints[size_t(parent)]).norm();
    }
    CHECK(ratio[1] == Approx(ratio[3]).epsilon(1e-4));
    CHECK(ratio[2] == Approx(ratio[4]).epsilon(1e-4));
    CHECK(ratio[2] / ratio[1] <= std::exp(2 * spread) * 1.0001f);
    CHECK(ratio[2] / ratio[1] >= std::exp(-2 * spread) / 1.0001f);
    if (std::abs(ratio[2] / ratio[1] - 1) > 0.01f) ++changed;
    // The skin follows: the joints' vertices stay on their joints, the middle of a bone stays in
    // its middle, and the knee carried by the thigh lands on the moved knee.
    for (int j = 0; j < 5; ++j)
      CHECK((p.mesh.vertices[size_t(j)] - moved[size_t(j)]).norm() < 1e-5f);
    for (int k = 0; k < 2; ++k) {
      const int j = k == 0 ? 1 : 3;
      CHECK((p.mesh.vertices[size_t(5 + 2 * k)] - (moved[size_t(j)] + moved[size_t(j) + 1]) / 2)
                .norm() < 1e-5f);
      CHECK((p.mesh.vertices[size_t(6 + 2 * k)] - moved[size_t(j) + 1]).norm() < 1e-5f);
    }
    // The motion keeps its rotations and its root path its direction (scaled with the body).
    CHECK(p.motion.rotations == motion.rotations);
    const Eigen::Vector3f path = motion.root_translations[3] - motion.root_translations[0];
    const Eigen::Vector3f moved_path =
        p.motion.root_translations[3] - p.motion.root_translations[0];
    CHECK(moved_path.norm() > 0);
    CHECK(moved_path.normalized().dot(path.normalized()) == Approx(1.0f).margin(1e-5));
  }
  CHECK(changed >= 6);  // the draws do change the proportions
}

TEST_CASE("dataset build: data.real_proportions reshapes train windows only", "[data]") {
  test::TempDir dir;
  test::write_import(dir, {{"adder", "adder"}, {"boa", "boa"}, {"cobra", "cobra"}});
  Config config = snake_species_config(dir);
  config.data.real_count = 9;
  config.data.zoo_count = 0;
  build_dataset(config, zoo_build(dir.path("as-imported"), 0));
  config.data.real_proportions = 0.3;
  build_dataset(config, zoo_build(dir.path("reshaped"), 0));
  const auto a = Dataset::open(dir.path("as-imported")), b = Dataset::open(dir.path("reshaped"));
  REQUIRE(a->samples().size() == 9);
  int train = 0;
  for (int64_t i = 0; i < int64_t(a->samples().size()); ++i) {
    const Sample before = a->read(i), after = b->read(i);
    REQUIRE(before.info.id == after.info.id);
    if (before.info.split == Split::train) {
      ++train;
      CHECK(before.rest != after.rest);
      CHECK(before.video != after.video);
    } else {
      CHECK(before.rest == after.rest);
      CHECK(before.video == after.video);
    }
  }
  CHECK(train > 0);
  CHECK(train < 9);
}

TEST_CASE("collate pads mixed joint counts with correct masks", "[data]") {
  test::TempDir dir;
  const Config config = small_data_config();
  build_dataset(config, zoo_build(dir.path("ds"), 10));
  const auto dataset = Dataset::open(dir.path("ds"));
  const Sample a = dataset->read(0), b = dataset->read(6);  // humanoid and snake
  REQUIRE(a.num_joints() != b.num_joints());
  BatchOptions options = BatchOptions::from(config.data);
  options.frames = int(config.data.frames) + 2;  // longer than the samples: padded frames
  const Batch batch = load_batch(*dataset, {0, 6}, options);
  const int64_t J = std::max(a.num_joints(), b.num_joints()), L = options.frames;
  const auto& in = batch.inputs;
  REQUIRE(in.rest.sizes() == torch::IntArrayRef({2, J, 3}));
  REQUIRE(batch.motion.sizes() == torch::IntArrayRef({2, L, J, 3}));
  CHECK(in.video.sizes() ==
        torch::IntArrayRef({2, L, 3, config.data.image_size, config.data.image_size}));
  CHECK(in.skin.sizes() == torch::IntArrayRef({2, J, config.data.vertex_samples}));
  for (int64_t i = 0; i < 2; ++i) {
    const Sample& s = i == 0 ? a : b;
    const int64_t Js = s.num_joints(), Ls = s.num_frames();
    CHECK(in.joint_mask[i].sum().item<int64_t>() == Js);
    CHECK(in.joint_mask[i].slice(0, 0, Js).all().item<bool>());
    CHECK(in.frame_mask[i].sum().item<int64_t>() == Ls);
    CHECK(in.frame_mask[i].slice(0, 0, Ls).all().item<bool>());
    // Real entries are the sample's; padding is zero.
    const auto real = torch::from_blob(const_cast<float*>(s.positions.data()), {Ls, Js, 3});
    CHECK(torch::allclose(batch.motion[i].slice(0, 0, Ls).slice(1, 0, Js), real));
    CHECK(batch.motion[i].slice(1, Js).abs().sum().item<float>() == 0.0f);
    CHECK(batch.motion[i].slice(0, Ls).abs().sum().item<float>() == 0.0f);
    CHECK(in.video[i].slice(0, Ls).abs().sum().item<float>() == 0.0f);
    CHECK(in.skin[i].slice(0, 0, Js).sum(0).sub(1.0).abs().max().item<float>() < 1e-5f);
    CHECK(in.skin[i].slice(0, 0, Js).sum().item<float>() ==
          Approx(double(config.data.vertex_samples)).epsilon(1e-5));
    CHECK(in.hops[i][0][Js - 1].item<int64_t>() == s.hops[size_t(Js - 1)]);
  }
  CHECK((in.relations[1].slice(0, b.num_joints()) == int64_t(Relation::none)).all().item<bool>());
}

TEST_CASE("clip tracks: a window's point tracks are its rows of the tracks over its clip",
          "[data]") {
  test::TempDir dir;
  Config config = small_data_config();
  config.data.frames = 12;  // clips of 12 frames, windows of 6 below
  config.data.image_size = 64;
  build_dataset(config, zoo_build(dir.path("ds"), 4));
  const auto dataset = Dataset::open(dir.path("ds"));
  std::vector<Sample> samples{dataset->read(2)};
  REQUIRE(samples[0].num_frames() == 12);
  BatchOptions options = BatchOptions::from(config.data);
  options.frames = 6;
  options.window_start = 4;
  const Batch plain = collate(samples, options, {5});
  CHECK(!plain.inputs.tracks.defined());
  options.clip_tracks = true;
  const Batch tracked = collate(samples, options, {5});
  // The window's frames are the same; its tracks are rows 4..9 of the clip's frames 0..9 tracked.
  CHECK(torch::equal(tracked.inputs.video, plain.inputs.video));
  options.frames = 10;
  options.window_start = 0;
  options.clip_tracks = false;
  const auto clip = collate(samples, options, {5}).inputs;
  const auto places = fit::joint_grid_place(clip.rest, clip.joint_mask, clip.video.size(3));
  const auto expected = fit::point_tracks(clip.video, clip.frame_mask, places, clip.joint_mask);
  REQUIRE(tracked.inputs.tracks.sizes() == torch::IntArrayRef({1, 6, clip.rest.size(1), 3}));
  CHECK(torch::allclose(tracked.inputs.tracks[0], expected[0].slice(0, 4, 10)));
  // Not the tracks of the window alone, which start at the rest places in its first frame.
  const auto window = fit::point_tracks(plain.inputs.video, plain.inputs.frame_mask, places,
                                        plain.inputs.joint_mask);
  CHECK(!torch::allclose(tracked.inputs.tracks, window));
  // The whole clip tracked once (as the sampler does): its rows 4..9 are the window's tracks.
  const auto whole = video_tracks(samples[0], config.data.image_size);
  REQUIRE(whole.sizes() == torch::IntArrayRef({12, clip.rest.size(1), 3}));
  CHECK(torch::equal(whole.slice(0, 4, 10), tracked.inputs.tracks[0]));
}

TEST_CASE("stored clip tracks: a window takes its rows, scaled, in step with the joints",
          "[data]") {
  test::TempDir dir;
  auto [s, config] = twelve_frame_sample(dir);
  const int64_t J = s.num_joints();
  // Stored tracks that are the video's own: collate gives what it tracks itself.
  const auto spots = video_tracks(s, 64).contiguous();  // [12, J, 3]
  s.tracks.assign(spots.data_ptr<float>(), spots.data_ptr<float>() + spots.numel());
  BatchOptions options = BatchOptions::from(config.data);
  options.frames = 6;
  options.window_start = 4;
  options.clip_tracks = true;
  Sample untracked = s;
  untracked.tracks.clear();
  const Batch tracked_here = collate({untracked}, options, {5});
  const Batch stored = collate({s}, options, {5});
  CHECK(torch::equal(stored.inputs.tracks, tracked_here.inputs.tracks));
  CHECK(torch::equal(stored.inputs.video, tracked_here.inputs.video));
  // Other stored tracks are what the window gets: they are not tracked again.
  Sample moved = s;
  for (size_t i = 1; i < moved.tracks.size(); i += 3) moved.tracks[i] += 2.0f;
  const auto shifted = collate({moved}, options, {5}).inputs.tracks;
  CHECK(torch::allclose(shifted.select(-1, 1), stored.inputs.tracks.select(-1, 1) + 2.0f));
  CHECK(torch::equal(shifted.select(-1, 0), stored.inputs.tracks.select(-1, 0)));

  // In pixels of the window's frames: 32 px frames halve them (centre to centre).
  BatchOptions small = options;
  small.image_size = 32;
  const auto halved = collate({s}, small, {5}).inputs.tracks;
  const auto expected = stored.inputs.tracks.clone();
  expected.slice(-1, 0, 2).add_(0.5).mul_(0.5).sub_(0.5);
  CHECK(torch::allclose(halved, expected, 0.0, 1e-5));
  // Topology augmentation keeps each track with its joint.
  Sample dropped = s;
  drop_end_joints(dropped, 1, 3);
  REQUIRE(dropped.num_joints() == J - 1);
  REQUIRE(dropped.tracks.size() == size_t(12 * (J - 1) * 3));
  for (int64_t j = 0, k = 0; j < J; ++j) {
    if (k < J - 1 && dropped.names[size_t(k)] == s.names[size_t(j)]) {
      for (int64_t l = 0; l < 12; ++l)
        for (int c = 0; c < 3; ++c)
          CHECK(dropped.tracks[size_t((l * (J - 1) + k) * 3 + c)] ==
                s.tracks[size_t((l * J + j) * 3 + c)]);
      ++k;
    }
  }
  Sample inserted = s;
  const int child = s.parents[size_t(J - 1)] >= 0 ? int(J - 1) : 1;
  const int parent = s.parents[size_t(child)];
  insert_joint(inserted, child);
  REQUIRE(inserted.tracks.size() == size_t(12 * (J + 1) * 3));
  for (int64_t l = 0; l < 12; ++l)
    CHECK(inserted.tracks[size_t((l * (J + 1) + child) * 3 + 1)] ==
          Approx(0.5f * (s.tracks[size_t((l * J + parent) * 3 + 1)] +
                         s.tracks[size_t((l * J + child) * 3 + 1)])));
}

TEST_CASE("searched roots: a window takes its rows; the rest pose where none", "[data]") {
  test::TempDir dir;
  auto [s, config] = twelve_frame_sample(dir);
  const int64_t J = s.num_joints();
  // Frame l turned by 0.1 l about +Y and moved by (0.05 l, 0, -0.02 l).
  for (int64_t l = 0; l < 12; ++l) {
    const float h = 0.1f * float(l), c = std::cos(h), n = std::sin(h);
    const std::vector<float> root = {c,  0, n, 0.05f * float(l), 0, 1, 0, 0,
                                     -n, 0, c, -0.02f * float(l)};
    s.roots.insert(s.roots.end(), root.begin(), root.end());
  }
  const auto roots = torch::tensor(s.roots).view({12, 3, 4});
  Sample without = s;
  without.roots.clear();
  BatchOptions options = BatchOptions::from(config.data);
  options.frames = 6;
  options.window_start = 4;
  CHECK_FALSE(collate({without}, options, {5}).inputs.roots.defined());
  const Batch mixed = collate({s, without}, options, {5, 6});
  REQUIRE(mixed.inputs.roots.sizes() == torch::IntArrayRef({2, 6, 3, 4}));
  CHECK(torch::equal(mixed.inputs.roots[0], roots.slice(0, 4, 10)));
  CHECK(torch::equal(mixed.inputs.roots[1], torch::eye(3, 4).expand({6, 3, 4})));
  // Topology augmentation leaves them: they move whatever joints the rest pose has.
  Sample inserted = s;
  insert_joint(inserted, int(J - 1));
  CHECK(inserted.roots == s.roots);
  Sample wrong = s;
  wrong.roots.resize(11 * 12);
  CHECK_THROWS_WITH(collate({wrong}, options, {5}),
                    Catch::Contains(s.info.id) && Catch::Contains("roots"));
}

TEST_CASE("the loader's order is seeded, bucketed, resumable and split over ranks", "[data]") {
  test::TempDir dir;
  const Config config = small_data_config();
  build_dataset(config, zoo_build(dir.path("ds"), 40));
  const auto dataset = Dataset::open(dir.path("ds"));
  LoaderOptions options;
  options.batch_size = 4;
  options.batch = BatchOptions::from(config.data);
  options.batch.random_crop = true;
  options.batch.image_augment = true;
  options.batch.topology_augment = 0.5;
  options.workers = 2;
  options.seed = 7;
  auto ids = [](const Batch& batch) {
    std::vector<std::string> out;
    for (const auto& info : batch.infos) out.push_back(info.id);
    return out;
  };
  Loader first(dataset, options);
  const int64_t per_epoch = first.batches_per_epoch();
  REQUIRE(per_epoch == int64_t(dataset->indices(Split::train).size()) / 4);
  std::vector<std::vector<std::string>> order;
  std::vector<torch::Tensor> motions;
  std::set<std::string> seen;
  for (int64_t k = 0; k < per_epoch + 2; ++k) {
    const Batch batch = first.next();
    order.push_back(ids(batch));
    motions.push_back(batch.motion);
    for (const auto& info : batch.infos) {
      CHECK(info.split == Split::train);
      if (k < per_epoch) CHECK(seen.insert(info.id).second);  // each sample once per epoch
    }
  }
  CHECK(first.state().epoch == 1);
  CHECK(first.state().batch == 2);

  // Resumed mid-epoch: the same batches, bit for bit (augmentation included).
  Loader resumed(dataset, options);
  resumed.restore({0, 3});
  for (int64_t k = 3; k < per_epoch + 2; ++k) {
    const Batch batch = resumed.next();
    CHECK(ids(batch) == order[size_t(k)]);
    CHECK(torch::equal(batch.motion, motions[size_t(k)]));
  }
  // Another seed, another order; the next epoch, another order.
  options.seed = 8;
  Loader other(dataset, options);
  std::vector<std::vector<std::string>> other_order;
  for (int64_t k = 0; k < per_epoch; ++k) other_order.push_back(ids(other.next()));
  CHECK(other_order !=
        std::vector<std::vector<std::string>>(order.begin(), order.begin() + per_epoch));
  CHECK(order[size_t(per_epoch)] != order[0]);

  // Two ranks take the halves of each global batch, with the same augmentation.
  options.seed = 7;
  options.world_size = 2;
  for (int rank = 0; rank < 2; ++rank) {
    options.rank = rank;
    Loader part(dataset, options);
    const Batch batch = part.next();
    const auto& whole = order[0];
    CHECK(ids(batch) ==
          std::vector<std::string>(whole.begin() + 2 * rank, whole.begin() + 2 * rank + 2));
    const auto expected = motions[0].slice(0, 2 * rank, 2 * rank + 2);
    const int64_t J = batch.motion.size(2);
    CHECK(torch::equal(batch.motion, expected.slice(2, 0, J)));
  }
}

TEST_CASE("topology augmentation keeps a valid tree, positions and skin", "[data]") {
  test::TempDir dir;
  const Config config = small_data_config();
  build_dataset(config, zoo_build(dir.path("ds"), 4));
  const auto dataset = Dataset::open(dir.path("ds"));
  const Sample original = dataset->read(2);  // a quadruped
  const int J = original.num_joints(), L = original.num_frames(), V = original.num_vertices();

  Sample dropped = original;
  drop_end_joints(dropped, 3, 1);
  REQUIRE(dropped.num_joints() == J - 3);
  CHECK(dropped.hops.size() == size_t((J - 3) * (J - 3)));
  for (int j = 0; j < dropped.num_joints(); ++j) {
    CHECK(dropped.parents[size_t(j)] < j);
    // The kept joints keep their names and trajectories.
    const int k =
        int(std::find(original.names.begin(), original.names.end(), dropped.names[size_t(j)]) -
            original.names.begin());
    REQUIRE(k < J);
    for (int l = 0; l < L; ++l)
      for (int c = 0; c < 3; ++c)
        CHECK(dropped.positions[size_t((l * (J - 3) + j) * 3 + c)] ==
              original.positions[size_t((l * J + k) * 3 + c)]);
  }
  for (int32_t joint : dropped.skin_joints) CHECK(joint < J - 3);

  Sample inserted = original;
  const int child = J - 1, parent = original.parents[size_t(child)];
  insert_joint(inserted, child);
  REQUIRE(inserted.num_joints() == J + 1);
  CHECK(inserted.parents[size_t(child)] == parent);
  CHECK(inserted.parents[size_t(child) + 1] == child);
  CHECK(inserted.names[size_t(child)] == original.names[size_t(child)] + "_in");
  for (int l = 0; l < L; ++l) {
    auto at = [](const Sample& s, int l, int j) {
      const float* p = s.positions.data() + (size_t(l) * s.num_joints() + j) * 3;
      return Eigen::Vector3f(p[0], p[1], p[2]);
    };
    const Eigen::Vector3f a = at(original, l, parent), b = at(original, l, child);
    CHECK((at(inserted, l, child) - (a + b) / 2).norm() < 1e-6f);
    CHECK((at(inserted, l, child + 1) - b).norm() == 0.0f);
  }
  // The skin still sums to one per vertex over the new joints.
  std::vector<float> sums(size_t(V), 0.0f);
  for (int v = 0; v < V; ++v)
    for (int k = 0; k < inserted.influences; ++k)
      if (inserted.skin_joints[size_t(v * inserted.influences + k)] >= 0)
        sums[size_t(v)] += inserted.skin_weights[size_t(v * inserted.influences + k)];
  for (float sum : sums) CHECK(sum == Approx(1.0f).margin(1e-5));
}
