// Hostile and broken inputs to every reader and every command, as one table: each row makes its
// bad input in a folder of its own and names the exit code and the words its one-line error must
// hold (the file or uri, the field, the limit or problem). Every row also checks that stderr is
// one line, that nothing it names as untouched was created or changed, and that no temporary file
// is left behind. A row marked known_open names a problem whose fix belongs to files being edited
// elsewhere: it checks only that the process neither crashed nor hung.
#include <sys/stat.h>
#include <unistd.h>
#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <memory>
#include <sstream>

#include "gltf_builder.h"
#include "helpers.h"
#include "skelmo/asset/bvh.h"
#include "skelmo/asset/gltf_import.h"
#include "skelmo/core/checksum.h"
#include "skelmo/core/config_io.h"
#include "skelmo/core/error.h"

namespace fs = std::filesystem;
using nlohmann::json;
using skelmo::test::GltfBuilder;
using skelmo::test::read_file;
using skelmo::test::Run;
using skelmo::test::run_command;
using skelmo::test::run_skelmo;
using skelmo::test::TempDir;

namespace {

// ---- inputs made in code ----

std::string write_bytes(const std::string& path, const std::string& bytes) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
  return path;
}

// hip (origin) -> knee (+1 y) -> foot (+1 y), one triangle per joint skinned to it, and a
// one-second clip "Bend" turning the knee.
GltfBuilder tiny_rig() {
  GltfBuilder b;
  b.add_node({{"name", "hip"}});
  b.add_node({{"name", "knee"}, {"translation", {0, 1, 0}}}, 0);
  b.add_node({{"name", "foot"}, {"translation", {0, 1, 0}}}, 1);
  std::vector<float> pos, wts, ibm;
  std::vector<uint16_t> jnt, idx;
  for (int j = 0; j < 3; ++j) {
    const float y = float(j);
    for (float dx : {-0.1f, 0.1f, 0.0f}) {
      idx.push_back(uint16_t(pos.size() / 3));
      pos.insert(pos.end(), {dx, y + (dx == 0 ? 0.1f : 0.0f), 0.0f});
      jnt.insert(jnt.end(), {uint16_t(j), 0, 0, 0});
      wts.insert(wts.end(), {1, 0, 0, 0});
    }
    const std::vector<float> inv = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -y, 0, 1};
    ibm.insert(ibm.end(), inv.begin(), inv.end());
  }
  json prim = {{"attributes",
                {{"POSITION", b.add_floats(pos, "VEC3", true, 34962)},
                 {"JOINTS_0", b.add_u16(jnt, "VEC4", 34962)},
                 {"WEIGHTS_0", b.add_floats(wts, "VEC4", false, 34962)}}},
               {"indices", b.add_u16(idx, "SCALAR", 34963)}};
  b.doc["meshes"].push_back({{"name", "body"}, {"primitives", {prim}}});
  b.doc["skins"].push_back(
      {{"joints", {0, 1, 2}}, {"inverseBindMatrices", b.add_floats(ibm, "MAT4")}});
  b.add_node({{"name", "mesh"}, {"mesh", 0}, {"skin", 0}});
  b.add_animation("Bend", {{1, "rotation", {0, 1}, {0, 0, 0, 1, 0, 0, 0.7071f, 0.7071f}}});
  return b;
}

// The rig as .gltf with its buffer at `uri` (not written: the row names where it points).
std::string rig_with_uri(const TempDir& dir, const std::string& uri) {
  return dir.write("asset/a.gltf", tiny_rig().gltf_text(uri));
}

// The rig with an image read from `uri` (tinygltf reads every image of the file).
std::string rig_with_image(const TempDir& dir, const std::string& uri) {
  auto b = tiny_rig();
  b.doc["images"] = {{{"uri", uri}}};
  return dir.write("asset/a.gltf", b.gltf_text());
}

uint32_t crc32(const std::string& bytes) {
  uint32_t crc = 0xFFFFFFFFu;
  for (unsigned char c : bytes) {
    crc ^= c;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

// A PNG of a signature, an IHDR claiming width x height RGB, a tiny IDAT and an IEND.
std::string png_header(uint32_t width, uint32_t height) {
  auto be32 = [](uint32_t v) {
    return std::string{char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
  };
  auto chunk = [&](const std::string& type, const std::string& data) {
    return be32(uint32_t(data.size())) + type + data + be32(crc32(type + data));
  };
  return std::string("\x89PNG\r\n\x1a\n", 8) +
         chunk("IHDR", be32(width) + be32(height) + std::string("\x08\x02\x00\x00\x00", 5)) +
         chunk("IDAT", std::string("\x78\x9c\x03\x00\x00\x00\x00\x01", 8)) + chunk("IEND", "");
}

// The rig as GLB with a base colour texture whose PNG claims width x height.
std::string rig_with_texture(const TempDir& dir, uint32_t width, uint32_t height) {
  auto b = tiny_rig();
  const std::string png = png_header(width, height);
  const int view = b.add_view(png.data(), png.size());
  b.doc["images"] = {{{"bufferView", view}, {"mimeType", "image/png"}}};
  b.doc["textures"] = {{{"source", 0}}};
  b.doc["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
  b.doc["meshes"][0]["primitives"][0]["material"] = 0;
  return b.write(dir.path("tex.glb"));
}

// A GLB whose JSON chunk nests `depth` arrays in a node's extras.
std::string deep_glb(const TempDir& dir, int depth) {
  auto b = tiny_rig();
  b.doc["nodes"][0]["extras"] = json::array();
  std::string text = b.doc.dump();
  text.replace(text.find("\"extras\":[]"), 11,
               "\"extras\":" + std::string(size_t(depth), '[') + std::string(size_t(depth), ']'));
  while (text.size() % 4) text += ' ';
  std::string glb = "glTF";
  auto u32 = [&](uint32_t v) { glb.append(reinterpret_cast<const char*>(&v), 4); };
  u32(2);
  u32(uint32_t(20 + text.size()));
  u32(uint32_t(text.size()));
  u32(0x4E4F534A);  // JSON
  return write_bytes(dir.path("deep.glb"), glb + text);
}

// A BVH of one root with `channels` and `frames` lines of `values`.
std::string bvh(const std::string& channels, const std::string& frames, const std::string& values) {
  return "HIERARCHY\nROOT hip\n{\n  OFFSET 0 0 0\n  CHANNELS " + channels +
         "\n  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\nMOTION\nFrames: " + frames +
         "\nFrame Time: 0.041667\n" + values;
}

std::string nested_yaml(int depth) {
  return "train:\n  lr: " + std::string(size_t(depth), '[') + std::string(size_t(depth), ']') +
         "\n";
}

// ---- what the rows share, made once: a rig, frames, a dataset and a checkpoint ----

struct Shared {
  TempDir dir;
  std::string rig, frames, dataset, checkpoint;
  Shared() {
    rig = tiny_rig().write(dir.path("rig.glb"));
    frames = dir.path("frames");
    fs::create_directories(frames);
    const cv::Mat frame(16, 16, CV_8UC3, cv::Scalar(40, 80, 120));
    for (const char* name : {"0000.png", "0001.png"}) cv::imwrite(frames + "/" + name, frame);
    dataset = dir.path("ds");
    REQUIRE(run_skelmo("dataset build -c configs/ci.yaml --count 4 --out " + dataset).code == 0);
    const Run trained =
        run_skelmo("train -c configs/ci.yaml --set data.root=" + dataset +
                   " --set train.steps=1 --set train.val_every=100 --set train.checkpoint_every=1"
                   " --set train.batch_size=2 --set run.threads=1 --run-dir " +
                   dir.path("run"));
    INFO(trained.err);
    REQUIRE(trained.code == 0);
    checkpoint = dir.path("run/checkpoints/step-00000001.pt");
    REQUIRE(fs::exists(checkpoint));
  }
};

const Shared& shared() {
  static const Shared s;
  return s;
}

// A copy of the shared dataset in the row's folder.
std::string dataset_copy(const TempDir& dir) {
  fs::copy(shared().dataset, dir.path("ds"), fs::copy_options::recursive);
  return dir.path("ds");
}

std::string shard_of(const std::string& dataset) {
  return dataset + "/shards/shard-00000.safetensors";
}

// The shared checkpoint copied into the row's folder, each stored zip entry whose name contains
// `entry` passed through `change` (same length: PyTorch's zip entries are stored) and its CRC-32
// rewritten to match (`fix_crc`): a well-formed file with other contents, as a diverged run or
// an edit would save it; without the fix, what a damaged download looks like.
std::string checkpoint_copy(const TempDir& dir, const std::string& entry,
                            const std::function<void(std::string&)>& change, bool fix_crc = true) {
  std::string bytes = read_file(shared().checkpoint);
  auto u16 = [&](size_t p) {
    return size_t(uint8_t(bytes[p])) | size_t(uint8_t(bytes[p + 1])) << 8;
  };
  auto u32 = [&](size_t p) { return u16(p) | u16(p + 2) << 16; };
  const size_t end = bytes.rfind("PK\x05\x06");  // the central directory lists the sizes
  REQUIRE(end != std::string::npos);
  size_t at = u32(end + 16);
  for (size_t k = 0; k < u16(end + 10); ++k) {
    const size_t at_entry = at;
    const size_t size = u32(at + 20), name_length = u16(at + 28);
    const std::string name = bytes.substr(at + 46, name_length);
    const size_t local = u32(at + 42), method = u16(at + 10);
    at += 46 + name_length + u16(at + 30) + u16(at + 32);
    if (name.find(entry) == std::string::npos || method != 0) continue;  // stored entries only
    const size_t data = local + 30 + u16(local + 26) + u16(local + 28);
    std::string content = bytes.substr(data, size);
    change(content);
    REQUIRE(content.size() == size);
    bytes.replace(data, size, content);
    if (!fix_crc) continue;
    const uint32_t crc = skelmo::crc32_of(reinterpret_cast<const uint8_t*>(content.data()), size);
    // The central directory's CRC, and the local one: in the header, or (flag bit 3, as torch
    // writes) in the data descriptor after the data, behind an optional signature.
    size_t local_crc = local + 14;
    if (u16(local + 6) & 8) local_crc = data + size + (u32(data + size) == 0x08074b50 ? 4 : 0);
    for (const size_t p : {local_crc, at_entry + 16})
      for (int i = 0; i < 4; ++i) bytes[p + size_t(i)] = char((crc >> (8 * i)) & 0xff);
  }
  return write_bytes(dir.path("changed.pt"), bytes);
}

// Every tensor of the checkpoint (model, EMA, optimizer) filled with NaN bytes.
std::string nan_checkpoint(const TempDir& dir) {
  return checkpoint_copy(dir, "/data/", [](std::string& c) { c.assign(c.size(), '\xff'); });
}

// The checkpoint's config says model.dim 48 where its weights are 32 wide.
std::string wrong_shape_checkpoint(const TempDir& dir) {
  return checkpoint_copy(dir, "data.pkl", [](std::string& c) {
    const size_t at = c.find("  dim: 32\n");
    REQUIRE(at != std::string::npos);
    c.replace(at, 10, "  dim: 48\n");
  });
}

std::string truncated_checkpoint(const TempDir& dir) {
  const std::string bytes = read_file(shared().checkpoint);
  return write_bytes(dir.path("cut.pt"), bytes.substr(0, bytes.size() / 2));
}

// ---- the table ----

struct Row {
  std::string name;
  // Makes the bad input in the row's folder; returns the skelmo argument line (or, for a
  // `library` row, what the reader is given).
  std::function<std::string(const TempDir&)> make;
  int code;
  std::vector<std::string> words;  // "{dir}" stands for the row's folder
  // Paths in the row's folder that the run must leave as they were (absent stays absent).
  std::vector<std::string> untouched = {};
  // A reader no command reads (BVH): called with make()'s text instead of running skelmo.
  std::function<void(const std::string&)> library = nullptr;
  std::string known_open = "";  // the problem, when its fix belongs to files edited elsewhere
  bool needs_non_root = false;  // an unreadable file is readable to root
};

}  // namespace

namespace {

// `skelmo config -c F ... --set K=V ...` in this process: load_config, the call the command
// makes (a process each would cost LibTorch's start, most of this test's time).
void config_line(const std::string& line) {
  std::istringstream words(line);
  std::vector<std::string> files, overrides;
  for (std::string word, value; words >> word;)
    if ((word == "-c" || word == "--set") && words >> value)
      (word == "-c" ? files : overrides).push_back(value);
  skelmo::load_config(files, overrides);
}

// `skelmo info ASSET [--set K=V ...]` in this process: the import the command makes.
void info_line(const std::string& line) {
  std::istringstream words(line);
  std::string asset;
  std::vector<std::string> overrides;
  for (std::string word, value; words >> word;)
    if (word == "--set" && words >> value)
      overrides.push_back(value);
    else if (word != "info")
      asset = word;
  skelmo::import_gltf(asset,
                      skelmo::import_options(skelmo::load_config({}, overrides).config.data));
}

// The rows read in this process by `reader` (config_line, info_line), but those named in `cli`:
// those run skelmo, as the rows whose reader could hang (under a timeout) or write on stderr.
std::vector<Row> in_process(std::vector<Row> rows, const std::vector<std::string>& cli,
                            const std::function<void(const std::string&)>& reader) {
  for (Row& row : rows)
    if (std::find(cli.begin(), cli.end(), row.name) == cli.end()) row.library = reader;
  return rows;
}

// .gltf files reading outside their folder, or what is not a regular file.
std::vector<Row> asset_access_rows() {
  const std::vector<std::string> cli = {"gltf buffer uri a FIFO", "gltf image uri a FIFO",
                                        "glb JSON chunk nested 100,000 deep"};
  return in_process(
      {
          {"gltf buffer uri ../../x (no such file)",
           [](const TempDir& d) { return "info " + rig_with_uri(d, "../../x.bin"); },
           2,
           {"a.gltf", "../../x.bin", "not found"}},
          {"gltf buffer uri ../x (a file outside)",
           [](const TempDir& d) {
             d.write("x.bin", std::string(200, 'x'));
             return "info " + rig_with_uri(d, "../x.bin");
           },
           2,
           {"a.gltf", "x.bin", "outside the asset's folder", "refused"}},
          {"gltf buffer uri percent-encoded ..",
           [](const TempDir& d) {
             d.write("x.bin", std::string(200, 'x'));
             return "info " + rig_with_uri(d, "%2E%2E/x.bin");
           },
           2,
           {"a.gltf", "x.bin", "outside the asset's folder", "refused"}},
          {"gltf buffer uri absolute path",
           [](const TempDir& d) { return "info " + rig_with_uri(d, "/etc/passwd"); },
           2,
           {"a.gltf", "/etc/passwd"}},
          {"gltf buffer uri file:// scheme",
           [](const TempDir& d) { return "info " + rig_with_uri(d, "file:///etc/passwd"); },
           2,
           {"a.gltf", "file:///etc/passwd"}},
          {"gltf buffer uri http:// scheme",
           [](const TempDir& d) { return "info " + rig_with_uri(d, "http://example.com/x.bin"); },
           2,
           {"a.gltf", "http://example.com/x.bin"}},
          {"gltf buffer uri a FIFO",
           [](const TempDir& d) {
             const std::string file = rig_with_uri(d, "fifo.bin");
             REQUIRE(mkfifo(d.path("asset/fifo.bin").c_str(), 0600) == 0);
             return "info " + file;
           },
           2,
           {"a.gltf", "fifo.bin", "not a regular file"}},
          {"gltf buffer uri a directory",
           [](const TempDir& d) {
             fs::create_directories(d.path("asset/sub"));
             return "info " + rig_with_uri(d, "sub");
           },
           2,
           {"a.gltf", "sub", "not a regular file"}},
          {"gltf image uri ../x.png (a file outside)",
           [](const TempDir& d) {
             d.write("x.png", "png");
             return "info " + rig_with_image(d, "../x.png");
           },
           2,
           {"a.gltf", "x.png", "outside the asset's folder", "refused"}},
          {"gltf image uri a FIFO",
           [](const TempDir& d) {
             const std::string file = rig_with_image(d, "fifo.png");
             REQUIRE(mkfifo(d.path("asset/fifo.png").c_str(), 0600) == 0);
             return "info " + file;
           },
           2,
           {"a.gltf", "fifo.png", "not a regular file"}},
          {"glb JSON chunk nested 100,000 deep",
           [](const TempDir& d) { return "info " + deep_glb(d, 100000); },
           2,
           {"deep.glb", "JSON nested deeper than the run.limits.json_depth limit of 64"}},
      },
      cli, info_line);
}

// A glTF file's fields: limits and what the spec does not allow.
std::vector<Row> asset_field_rows() {
  auto changed = [](const std::string& name, std::function<void(GltfBuilder&)> change) {
    return [name, change](const TempDir& d) {
      auto b = tiny_rig();
      change(b);
      return "info " + b.write(d.path(name));
    };
  };
  const std::vector<std::string> cli = {
      "asset over the 2 GiB limit (sparse)", "texture PNG claiming 60000 x 60000",
      "texture PNG claiming 20000 x 20000", "texture over a lowered run.limits.image_side",
      "asset over a lowered run.limits.file_bytes"};
  return in_process(
      {
          {"asset over the 2 GiB limit (sparse)",
           [](const TempDir& d) {
             const std::string file = write_bytes(d.path("big.glb"), "glTF");
             fs::resize_file(file, uintmax_t(3) << 30);
             return "info " + file;
           },
           2,
           {"big.glb", "3221225472 bytes", "run.limits.file_bytes limit of 2147483648"}},
          {"skeleton over data.max_joints",
           [](const TempDir& d) {
             return "info " + tiny_rig().write(d.path("rig.glb")) + " --set data.max_joints=2";
           },
           2,
           {"rig.glb", "skin 0", "3 joints", "data.max_joints = 2"}},
          {"accessor count beyond its buffer view",
           changed("count.glb", [](GltfBuilder& b) { b.doc["accessors"][0]["count"] = 100000; }),
           2,
           {"count.glb", "accessor 0", "100000 elements", "exceed bufferView"}},
          {"texture PNG claiming 60000 x 60000",
           [](const TempDir& d) { return "info " + rig_with_texture(d, 60000, 60000); },
           2,
           {"tex.glb", "image 0", "60000 x 60000", "run.limits.image_side limit of 16384"}},
          {"texture PNG claiming 20000 x 20000",
           [](const TempDir& d) { return "info " + rig_with_texture(d, 20000, 20000); },
           2,
           {"tex.glb", "image 0", "20000 x 20000", "16384"}},
          {"texture over a lowered run.limits.image_side",
           [](const TempDir& d) {
             return "info " + rig_with_texture(d, 2000, 2000) + " --set run.limits.image_side=1000";
           },
           2,
           {"tex.glb", "image 0", "2000 x 2000", "run.limits.image_side limit of 1000"}},
          {"asset over a lowered run.limits.file_bytes",
           [](const TempDir& d) {
             return "info " + tiny_rig().write(d.path("rig.glb")) +
                    " --set run.limits.file_bytes=100";
           },
           2,
           {"rig.glb", "run.limits.file_bytes limit of 100 bytes"}},
          {"asset.version 1.0",
           changed("v1.glb", [](GltfBuilder& b) { b.doc["asset"]["version"] = "1.0"; }),
           2,
           {"v1.glb", "asset.version is '1.0'", "glTF 2.x"}},
          {"asset.version 3.0",
           changed("v3.glb", [](GltfBuilder& b) { b.doc["asset"]["version"] = "3.0"; }),
           2,
           {"v3.glb", "asset.version is '3.0'"}},
          {"node matrix of 15 numbers",
           changed(
               "m.glb",
               [](GltfBuilder& b) { b.doc["nodes"][1]["matrix"] = std::vector<double>(15, 0.0); }),
           2,
           {"m.glb", "node 1", "matrix has 15 numbers"}},
          {"positions stored as unsigned bytes",
           changed("u8.glb", [](GltfBuilder& b) { b.doc["accessors"][0]["componentType"] = 5121; }),
           2,
           {"u8.glb", "POSITION", "componentType 5121 is not allowed"}},
          {"JSON number 1e999 (Inf) in a translation",
           [](const TempDir& d) {
             std::string text = tiny_rig().gltf_text();
             const std::string from = "\"translation\":[0,1,0]";
             text.replace(text.find(from), from.size(), "\"translation\":[0,1e999,0]");
             return "info " + d.write("inf.gltf", text);
           },
           2,
           {"inf.gltf", "number overflow", "1e999"}},
          {"node parent cycle",
           changed("cycle.glb",
                   [](GltfBuilder& b) {
                     b.doc["nodes"][2]["children"] = {0};
                     b.doc["scenes"][0]["nodes"] = {3};
                   }),
           2,
           {"cycle.glb", "parent cycle"}},
          {"no skin",
           changed("box.glb",
                   [](GltfBuilder& b) {
                     b.doc.erase("skins");
                     b.doc["nodes"][3].erase("skin");
                   }),
           2,
           {"box.glb", "no skin"}},
          {"animation output shorter than its input",
           changed("keys.glb",
                   [](GltfBuilder& b) {
                     const int output = b.doc["animations"][0]["samplers"][0]["output"];
                     b.doc["accessors"][output]["count"] = 1;
                   }),
           2,
           {"keys.glb", "animation 'Bend' channel 0", "2 keyframe times but 1 rotation"}},
      },
      cli, info_line);
}

// Asset paths.
std::vector<Row> asset_path_rows() {
  auto rig = [](const TempDir& d) { return tiny_rig().write(d.path("rig.glb")); };
  const std::vector<std::string> cli = {"asset unreadable (chmod 000)"};
  return in_process(
      {
          {"asset path a directory",
           [](const TempDir& d) {
             fs::create_directories(d.path("folder.glb"));
             return "info " + d.path("folder.glb");
           },
           2,
           {"folder.glb", "not a regular file"}},
          {"asset missing",
           [](const TempDir& d) { return "info " + d.path("none.glb"); },
           2,
           {"none.glb", "cannot open file"}},
          {"asset path of 5,000 characters",
           [](const TempDir& d) { return "info " + d.path(std::string(4996, 'a') + ".glb"); },
           2,
           {"aaaa.glb", "cannot open file"}},
          {"asset unreadable (chmod 000)",
           [rig](const TempDir& d) {
             const std::string file = rig(d);
             fs::permissions(file, fs::perms::none);
             return "info " + file;
           },
           2,
           {"rig.glb", "cannot open file"},
           {},
           nullptr,
           "",
           true},
          {"asset empty",
           [](const TempDir& d) { return "info " + d.write("empty.glb", ""); },
           2,
           {"empty.glb", "empty file"}},
          {"asset truncated GLB",
           [](const TempDir& d) {
             const auto bytes = tiny_rig().glb();
             return "info " +
                    write_bytes(d.path("cut.glb"), std::string(bytes.begin(), bytes.begin() + 60));
           },
           2,
           {"cut.glb", "cannot read GLB"}},
          {"asset text, not glTF",
           [](const TempDir& d) { return "info " + d.write("t.gltf", "hi"); },
           2,
           {"t.gltf", "cannot read glTF JSON"}},
      },
      cli, info_line);
}

// skelmo info's flags.
std::vector<Row> info_flag_rows() {
  auto rig = [](const TempDir& d) { return tiny_rig().write(d.path("rig.glb")); };
  return {
      {"info --anim names no clip",
       [rig](const TempDir& d) { return "info " + rig(d) + " --anim Run"; },
       2,
       {"rig.glb", "Run"}},
      {"info --anim index out of range",
       [rig](const TempDir& d) { return "info " + rig(d) + " --anim 7"; },
       2,
       {"rig.glb", "7"}},
      {"info --yaw nan",
       [rig](const TempDir& d) { return "info " + rig(d) + " --yaw nan"; },
       2,
       {"--yaw", "nan"}},
      {"info --yaw inf",
       [rig](const TempDir& d) { return "info " + rig(d) + " --yaw inf"; },
       2,
       {"--yaw", "inf"}},
      {"info --fps -1",
       [rig](const TempDir& d) { return "info " + rig(d) + " --fps -1"; },
       2,
       {"--fps"}},
      {"info --fps nan",
       [rig](const TempDir& d) { return "info " + rig(d) + " --fps nan"; },
       2,
       {"--fps", "nan"}},
      {"info --fps 1e6 (a clip of a million frames)",
       [rig](const TempDir& d) {
         return "info " + rig(d) + " --anim 0 --fps 1e6 --joints-out " + d.path("j.json");
       },
       2,
       {"rig.glb", "animation 'Bend'", "frames at", "run.limits.clip_frames limit of 1000000"},
       {"j.json"}},
      {"info --fps 1e12 (frames past int)",
       [rig](const TempDir& d) {
         return "info " + rig(d) + " --anim 0 --fps 1e12 --joints-out " + d.path("j.json");
       },
       2,
       {"--fps", "1e12", "[0, 1e+06]"},
       {"j.json"}},
      {"info --joints-out an existing directory",
       [rig](const TempDir& d) {
         fs::create_directories(d.path("j.json"));
         return "info " + rig(d) + " --anim 0 --joints-out " + d.path("j.json");
       },
       2,
       {"j.json"},
       {"j.json"}},
      {"info --joints-out in a missing folder",
       [rig](const TempDir& d) {
         return "info " + rig(d) + " --anim 0 --joints-out " + d.path("none/j.json");
       },
       2,
       {"none/j.json"},
       {"none"}},
      {"info --glb-out over an existing file is replaced whole or kept",
       [rig](const TempDir& d) {
         d.write("keep.glb", "keep");
         return "info " + rig(d) + " --anim Run --glb-out " + d.path("keep.glb");
       },
       2,
       {"Run"},
       {"keep.glb"}},
  };
}

// BVH text (read by the tests and tools; no command reads it).
std::vector<Row> bvh_rows() {
  const auto read = [](const std::string& text) { skelmo::read_bvh_text(text, "x.bvh"); };
  auto row = [read](std::string name, std::string text, std::vector<std::string> words) {
    return Row{
        std::move(name), [text](const TempDir&) { return text; }, 2, std::move(words), {}, read};
  };
  const std::string channels = "3 Xrotation Yrotation Zrotation";
  return {
      row("bvh truncated in the hierarchy", bvh(channels, "1", "0 0 0\n").substr(0, 40),
          {"x.bvh", "unexpected 'CH'"}),
      row("bvh truncated in the motion", bvh(channels, "3", "10 10 10\n10 10 10\n10 10"),
          {"x.bvh", "frame 2", "too few values"}),
      row("bvh Frames past what the text holds", bvh(channels, "3", "0 0 0\n0 0"),
          {"x.bvh", "Frames: 3 needs 9 values", "cannot hold"}),
      row("bvh 7 channels", bvh("7 Xrotation Yrotation Zrotation", "1", "0 0 0\n"),
          {"x.bvh", "CHANNELS"}),
      row("bvh unknown channel name", bvh("3 Xrotation Yrotation Wrotation", "1", "0 0 0\n"),
          {"x.bvh", "Wrotation"}),
      row("bvh Frames: 2,000,000,000 in a tiny file", bvh(channels, "2000000000", "0 0 0\n"),
          {"x.bvh", "Frames", "2000000000"}),
      row("bvh negative frame count", bvh(channels, "-5", ""), {"x.bvh", "MOTION"}),
      row("bvh nan value", bvh(channels, "1", "0 nan 0\n"), {"x.bvh", "frame 0"}),
      row("bvh not a BVH", "hello", {"x.bvh", "expected HIERARCHY"}),
      row("bvh unbalanced braces", "HIERARCHY\n}\n", {"x.bvh", "unbalanced"}),
  };
}

// Config files, their includes and --set.
std::vector<Row> config_file_rows() {
  auto file = [](std::string name, std::string text) {
    return [name, text](const TempDir& d) { return "config -c " + d.write(name, text); };
  };
  const std::vector<std::string> cli = {"extends /dev/zero", "extends a FIFO", "-c /dev/zero",
                                        "extends a missing file", "YAML nested 100,000 deep"};
  return in_process(
      {
          {"extends cycle",
           [](const TempDir& d) {
             d.write("b.yaml", "extends: a.yaml\n");
             return "config -c " + d.write("a.yaml", "extends: b.yaml\n");
           },
           2,
           {"extends cycle", "a.yaml"}},
          {"extends itself",
           file("self.yaml", "extends: self.yaml\n"),
           2,
           {"extends cycle", "self.yaml"}},
          {"extends fan-out of 70 files",
           [](const TempDir& d) {
             std::string list;
             for (int k = 0; k < 70; ++k)
               list += (k ? ", " : "") + d.write("f" + std::to_string(k) + ".yaml", "{}\n");
             return "config -c " + d.write("fan.yaml", "extends: [" + list + "]\n");
           },
           2,
           {"extends reaches more than 64"}},
          {"extends diamonds doubling 40 levels (read once each)",
           [](const TempDir& d) {
             for (int k = 0; k < 40; ++k)
               d.write("f" + std::to_string(k) + ".yaml", "extends: [f" + std::to_string(k + 1) +
                                                              ".yaml, f" + std::to_string(k + 1) +
                                                              ".yaml]\n");
             d.write("f40.yaml", "train:\n  lr: 0.001\n");
             return "config -c " + d.path("f0.yaml") + " --set train.lr=2";
           },
           2,
           {"--set train.lr=2", "out of range"}},
          {"extends /dev/zero", file("z.yaml", "extends: /dev/zero\n"), 2, {"z.yaml", "/dev/zero"}},
          {"extends a FIFO",
           [](const TempDir& d) {
             REQUIRE(mkfifo(d.path("fifo.yaml").c_str(), 0600) == 0);
             return "config -c " + d.write("a.yaml", "extends: fifo.yaml\n");
           },
           2,
           {"a.yaml", "fifo.yaml"}},
          {"extends a missing file",
           file("m.yaml", "extends: none.yaml\n"),
           2,
           {"m.yaml", "none.yaml", "cannot read config file"}},
          {"-c /dev/zero",
           [](const TempDir&) { return std::string("config -c /dev/zero"); },
           2,
           {"/dev/zero"}},
          {"-c a directory",
           [](const TempDir& d) { return "config -c " + d.path(); },
           2,
           {"cannot read config file"}},
          {"duplicate YAML key",
           file("dup.yaml", "train:\n  lr: 0.001\n  lr: 0.002\n"),
           2,
           {"dup.yaml:3", "train.lr", "duplicate key"}},
          {"unknown key in a file",
           file("u.yaml", "model:\n  injection:\n    enabeld: true\n"),
           2,
           {"u.yaml:3", "enabeld", "unknown key"}},
          {"value out of range in a file",
           file("r.yaml", "train:\n  lr: -1\n"),
           2,
           {"r.yaml:2", "train.lr", "out of range"}},
          {"wrong type in a file",
           file("t.yaml", "train:\n  steps: many\n"),
           2,
           {"t.yaml:2", "train.steps", "many"}},
          {".nan in a file",
           file("nan.yaml", "train:\n  lr: .nan\n"),
           2,
           {"nan.yaml:2", "train.lr"}},
          {"YAML nested 100,000 deep",
           file("deep.yaml", nested_yaml(100000)),
           2,
           {"deep.yaml:2", "levels deep, past the YAML parser's limit"}},
          {"YAML syntax error", file("syntax.yaml", "train: [\n"), 2, {"syntax.yaml"}},
          {"a section that is not a map", file("s.yaml", "train: 3\n"), 2, {"s.yaml", "train"}},
      },
      cli, config_line);
}

std::vector<Row> config_set_rows() {
  auto set = [](std::string args) {
    return [args](const TempDir&) { return "config -c configs/ci.yaml " + args; };
  };
  const std::vector<std::string> cli = {"--set typo", "--set nan", "config --no-such-flag",
                                        "no command", "unknown command"};
  return in_process(
      {
          {"--set typo", set("--set train.lrr=1"), 2, {"train.lrr", "unknown key"}},
          {"--set type error", set("--set train.steps=abc"), 2, {"train.steps", "abc"}},
          {"--set without =", set("--set train.lr"), 2, {"--set train.lr", "section.key=value"}},
          {"--set nan", set("--set train.lr=nan"), 2, {"train.lr", "nan"}},
          {"--set inf", set("--set train.lr=inf"), 2, {"train.lr", "inf"}},
          {"--set integer overflow",
           set("--set train.steps=99999999999999999999"),
           2,
           {"train.steps", "99999999999999999999"}},
          {"--set fraction for an integer",
           set("--set train.steps=1.5"),
           2,
           {"train.steps", "1.5"}},
          {"--set unknown section", set("--set trian.lr=1"), 2, {"trian"}},
          {"config --no-such-flag", set("--no-such-flag"), 2, {"--no-such-flag"}},
          {"no command", [](const TempDir&) { return std::string(""); }, 2, {"subcommand"}},
          {"unknown command",
           [](const TempDir&) { return std::string("frobnicate"); },
           2,
           {"frobnicate", "unknown command"}},
      },
      cli, config_line);
}

// skelmo zoo.
std::vector<Row> zoo_rows() {
  return {
      {"zoo sample --family dragon",
       [](const TempDir& d) { return "zoo sample --family dragon --out " + d.path("o"); },
       2,
       {"--family", "dragon"},
       {"o"}},
      {"zoo sample --motion fly",
       [](const TempDir& d) {
         return "zoo sample --family fish --motion fly --out " + d.path("o");
       },
       2,
       {"--motion", "'fly' is not allowed"},
       {"o"}},
      {"zoo sample --out an existing file",
       [](const TempDir& d) {
         d.write("o", "keep");
         return "zoo sample --family fish --frames 2 --size 16 --out " + d.path("o");
       },
       2,
       {"{dir}/o", "cannot create folder"},
       {"o"}},
      {"zoo sample --frames 0",
       [](const TempDir& d) { return "zoo sample --frames 0 --out " + d.path("o"); },
       2,
       {"--frames"},
       {"o"}},
      {"zoo sample --frames 10000 --size 2048 (126 GB of frames)",
       [](const TempDir& d) {
         return "zoo sample --family fish --frames 10000 --size 2048 --out " + d.path("o");
       },
       2,
       {"10000 frames of 2048 x 2048 pixels", "run.limits.video_gib limit of 4"},
       {"o"}},
      {"zoo sample --seed -1",
       [](const TempDir& d) { return "zoo sample --seed -1 --frames 2 --out " + d.path("o"); },
       2,
       {"--seed"},
       {"o"}},
      {"zoo sheet --out an existing directory",
       [](const TempDir& d) {
         fs::create_directories(d.path("sheet.png"));
         return "zoo sheet --per-family 1 --size 32 --out " + d.path("sheet.png");
       },
       2,
       {"sheet.png"},
       {"sheet.png"}},
  };
}

// skelmo render and import 0ad.
std::vector<Row> render_import_rows() {
  auto rig = [](const TempDir& d) { return tiny_rig().write(d.path("rig.glb")); };
  return {
      {"render a missing asset",
       [](const TempDir& d) { return "render " + d.path("none.glb") + " --out " + d.path("o"); },
       2,
       {"none.glb", "cannot open file"},
       {"o"}},
      {"render --size 0",
       [rig](const TempDir& d) { return "render " + rig(d) + " --size 0 --out " + d.path("o"); },
       2,
       {"--size: 0", "data.max_render_size"},
       {"o"}},
      {"render --view top",
       [rig](const TempDir& d) { return "render " + rig(d) + " --view top --out " + d.path("o"); },
       2,
       {"--view", "top"},
       {"o"}},
      {"render --anim 5 of one clip",
       [rig](const TempDir& d) { return "render " + rig(d) + " --anim 5 --out " + d.path("o"); },
       2,
       {"rig.glb", "5"},
       {"o"}},
      {"render --frames 100000 --size 2048 of a 1000-second clip",
       [](const TempDir& d) {
         auto b = tiny_rig();
         b.doc["animations"].clear();
         b.add_animation("Long",
                         {{1, "rotation", {0, 1000}, {0, 0, 0, 1, 0, 0, 0.7071f, 0.7071f}}});
         return "render " + b.write(d.path("long.glb")) + " --frames 100000 --size 2048 --out " +
                d.path("o");
       },
       2,
       {"24001 frames of 2048 x 2048 pixels", "run.limits.video_gib limit of 4"},
       {"o"}},
      {"render --out an existing file",
       [rig](const TempDir& d) {
         d.write("o", "keep");
         return "render " + rig(d) + " --frames 2 --size 16 --out " + d.path("o");
       },
       2,
       {"{dir}/o"},
       {"o"}},
      {"render --supersample 9",
       [rig](const TempDir& d) {
         return "render " + rig(d) + " --supersample 9 --out " + d.path("o");
       },
       2,
       {"--supersample"},
       {"o"}},
      {"import 0ad --root without the zip",
       [](const TempDir& d) { return "import 0ad --root " + d.path() + " --out " + d.path("o"); },
       2,
       {"mods/public/public.zip", "no such file"},
       {"o"}},
      {"import 0ad a corrupt zip",
       [](const TempDir& d) {
         d.write("mods/public/public.zip", "PK\x03\x04 this is not a zip archive at all");
         return "import 0ad --root " + d.path() + " --out " + d.path("o");
       },
       2,
       {"public.zip", "cannot open as a zip archive"},
       {"o"}},
      {"import 0ad an empty zip",
       [](const TempDir& d) {
         write_bytes(d.path("public.zip"), std::string("PK\x05\x06", 4) + std::string(18, '\0'));
         return "import 0ad --root " + d.path("public.zip") + " --out " + d.path("o");
       },
       2,
       {"public.zip"},
       {"o"}},
      {"import 0ad --reserved of no such species",
       [](const TempDir& d) {
         write_bytes(d.path("public.zip"), std::string("PK\x05\x06", 4) + std::string(18, '\0'));
         return "import 0ad --root " + d.path("public.zip") + " --reserved dragon --out " +
                d.path("o");
       },
       2,
       {"--reserved dragon"},
       {"o"}},
  };
}

// The shared dataset's shard with the bytes of tensor `name` filled with `byte`.
// Fills one tensor of a shard with `byte` and rewrites its CRC-32 in the header: a well-formed
// shard whose values are wrong, as a faulty writer would leave it.
std::string fill_tensor(const std::string& shard, const std::string& name, char byte) {
  std::string bytes = read_file(shard);
  uint64_t length = 0;
  std::memcpy(&length, bytes.data(), 8);
  json header = json::parse(bytes.substr(8, length));
  const auto range = header.at(name).at("data_offsets");
  std::string data = bytes.substr(8 + length);
  const size_t begin = size_t(range[0]), end = size_t(range[1]);
  std::fill(data.begin() + long(begin), data.begin() + long(end), byte);
  json sums = json::parse(header["__metadata__"]["crc32"].get<std::string>());
  sums[name] = skelmo::crc32_of(reinterpret_cast<const uint8_t*>(data.data()) + begin, end - begin);
  header["__metadata__"]["crc32"] = sums.dump();
  std::string text = header.dump();
  text.append((8 - text.size() % 8) % 8, ' ');
  std::string out(8, '\0');
  for (int i = 0; i < 8; ++i) out[size_t(i)] = char((text.size() >> (8 * i)) & 0xff);
  return write_bytes(shard, out + text + data);
}

std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

// skelmo dataset build.
std::vector<Row> dataset_build_rows() {
  const std::string build = "dataset build -c configs/ci.yaml --count 2 ";
  return {
      {"dataset build --count 0",
       [build](const TempDir& d) {
         return "dataset build -c configs/ci.yaml --count 0 --out " + d.path("o");
       },
       2,
       {"--count"},
       {"o"}},
      {"dataset build --shard 3/2",
       [build](const TempDir& d) { return build + "--shard 3/2 --out " + d.path("o"); },
       2,
       {"--shard 3/2"},
       {"o"}},
      {"dataset build --out an existing file",
       [build](const TempDir& d) { return build + "--out " + d.write("o", "keep"); },
       2,
       {"{dir}/o"},
       {"o"}},
      {"dataset build --assets a missing folder",
       [build](const TempDir& d) {
         return build + "--assets " + d.path("none") + " --out " + d.path("o");
       },
       2,
       {"none"},
       {"o"}},
      {"dataset build data.real_root without index.json",
       [build](const TempDir& d) {
         fs::create_directories(d.path("real"));
         return build + "--set data.real_root=" + d.path("real") + " --out " + d.path("o");
       },
       2,
       {"real", "no index.json"},
       {"o"}},
      {"dataset build data.real_root index.json not JSON",
       [build](const TempDir& d) {
         d.write("real/index.json", "{\"characters\": [");
         return build + "--set data.real_root=" + d.path("real") + " --out " + d.path("o");
       },
       2,
       {"index.json", "not JSON"},
       {"o"}},
      {"dataset build data.real_root index.json without characters",
       [build](const TempDir& d) {
         d.write("real/index.json", "{\"format\": 1}");
         return build + "--set data.real_root=" + d.path("real") + " --out " + d.path("o");
       },
       2,
       {"index.json", "characters"},
       {"o"}},
  };
}

// skelmo dataset stats and tracks on damaged datasets: copies of the shared one.
std::vector<Row> dataset_stats_rows() {
  auto stats = [](std::function<void(const std::string&)> damage) {
    return [damage](const TempDir& d) {
      const std::string ds = dataset_copy(d);
      damage(ds);
      return "dataset stats " + ds + " --out " + d.path("report");
    };
  };
  return {
      {"dataset stats of a missing folder",
       [](const TempDir& d) {
         return "dataset stats " + d.path("none") + " --out " + d.path("report");
       },
       2,
       {"none", "not a dataset"},
       {"report"}},
      {"dataset stats manifest.json truncated",
       stats([](const std::string& ds) { fs::resize_file(ds + "/manifest.json", 20); }),
       2,
       {"manifest.json", "not JSON"},
       {"report"}},
      {"dataset stats dataset.json of another format",
       stats([](const std::string& ds) {
         std::ofstream(ds + "/dataset.json") << "{\"format\": \"other\"}";
       }),
       2,
       {"dataset.json", "format"},
       {"report"}},
      {"dataset stats shard truncated",
       stats([](const std::string& ds) { fs::resize_file(shard_of(ds), 2000); }),
       2,
       {"shard-00000.safetensors"},
       {"report"}},
      {"dataset stats shard missing",
       stats([](const std::string& ds) { fs::remove(shard_of(ds)); }),
       2,
       {"shard-00000.safetensors"},
       {"report"}},
      {"dataset stats shard header length huge",
       stats([](const std::string& ds) {
         std::string bytes = read_file(shard_of(ds));
         bytes.replace(0, 8, std::string(8, '\x7f'));
         write_bytes(shard_of(ds), bytes);
       }),
       2,
       {"shard-00000.safetensors", "header"},
       {"report"}},
      {"dataset stats sample record damaged",
       stats([](const std::string& ds) {
         write_bytes(shard_of(ds),
                     replace_once(read_file(shard_of(ds)), "\\\"info\\\"", "\\\"infx\\\""));
       }),
       2,
       {"shard-00000.safetensors", "sample 0", "'info'"},
       {"report"}},
      {"dataset stats positions hold NaN",
       stats([](const std::string& ds) { fill_tensor(shard_of(ds), "0000/positions", '\xff'); }),
       2,
       {"shard-00000.safetensors", "positions", "not finite"},
       {"report"}},
      {"dataset stats --out an existing file",
       [](const TempDir& d) {
         return "dataset stats " + shared().dataset + " --out " + d.write("report", "keep");
       },
       2,
       {"{dir}/report"},
       {"report"}},
      {"dataset tracks of a folder that is no dataset",
       [](const TempDir& d) {
         fs::create_directories(d.path("none"));
         return "dataset tracks " + d.path("none") + " -c configs/ci.yaml --out " + d.path("o");
       },
       2,
       {"none", "not a dataset"},
       {"o"}},
  };
}

// skelmo train, eval and export: checkpoints and run directories.
std::vector<Row> checkpoint_rows() {
  const std::string train =
      "train -c configs/ci.yaml --set train.steps=1 --set train.batch_size=2 --set run.threads=1 ";
  auto data = [train](const TempDir& d) {
    return train + "--set data.root=" + shared().dataset + " --run-dir " + d.path("run");
  };
  return {
      {"train data.root missing",
       [train](const TempDir& d) {
         return train + "--set data.root=" + d.path("none") + " --run-dir " + d.path("run");
       },
       2,
       {"none"},
       {"run"}},
      {"train --run-dir an existing file",
       [train](const TempDir& d) {
         return train + "--set data.root=" + shared().dataset + " --run-dir " +
                d.write("run", "keep");
       },
       2,
       {"{dir}/run"},
       {"run"}},
      {"train --resume with no checkpoint",
       [train](const TempDir& d) {
         fs::create_directories(d.path("run"));
         return train + "--set data.root=" + shared().dataset + " --resume --run-dir " +
                d.path("run");
       },
       2,
       {"run", "checkpoint"}},
      {"train --from a missing checkpoint",
       [data](const TempDir& d) { return data(d) + " --from " + d.path("none.pt"); },
       2,
       {"none.pt", "no such file"},
       {"run"}},
      {"train --weights a text file",
       [data](const TempDir& d) { return data(d) + " --weights " + d.write("t.pt", "hello"); },
       2,
       {"t.pt", "cannot be read"},
       {"run"}},
      {"train --weights whose weights hold NaN",
       [data](const TempDir& d) { return data(d) + " --weights " + nan_checkpoint(d); },
       2,
       {"changed.pt", "holds NaN or Inf"},
       {"run"}},
      {"export --checkpoint truncated",
       [](const TempDir& d) {
         return "export --checkpoint " + truncated_checkpoint(d) + " --out " + d.path("m.pt");
       },
       2,
       {"cut.pt", "cannot be read"},
       {"m.pt"}},
      {"export --checkpoint a dataset shard (not a checkpoint)",
       [](const TempDir& d) {
         return "export --checkpoint " + shard_of(shared().dataset) + " --out " + d.path("m.pt");
       },
       2,
       {"shard-00000.safetensors", "checkpoint"},
       {"m.pt"}},
      {"export --checkpoint missing",
       [](const TempDir& d) {
         return "export --checkpoint " + d.path("none.pt") + " --out " + d.path("m.pt");
       },
       2,
       {"none.pt", "no such file"},
       {"m.pt"}},
      {"export without --run or --checkpoint",
       [](const TempDir& d) { return "export --out " + d.path("m.pt"); },
       2,
       {"exactly one of --run DIR and --checkpoint FILE"},
       {"m.pt"}},
      {"export --out an existing directory",
       [](const TempDir& d) {
         fs::create_directories(d.path("m.pt"));
         return "export --checkpoint " + shared().checkpoint + " --out " + d.path("m.pt");
       },
       2,
       {"m.pt"},
       {"m.pt"}},
      {"export --out in a missing folder",
       [](const TempDir& d) {
         return "export --checkpoint " + shared().checkpoint + " --out " + d.path("no/m.pt");
       },
       2,
       {"no/m.pt"},
       {"no"}},
      {"export a checkpoint whose weights hold NaN",
       [](const TempDir& d) {
         return "export --checkpoint " + nan_checkpoint(d) + " --out " + d.path("m.pt");
       },
       2,
       {"changed.pt", "weight", "holds NaN or Inf"},
       {"m.pt"}},
      {"export a checkpoint with one flipped bit (its CRC-32 not matching)",
       [](const TempDir& d) {
         const std::string damaged = checkpoint_copy(
             d, "/data/", [](std::string& c) { c[c.size() / 2] ^= 0x04; }, false);
         return "export --checkpoint " + damaged + " --out " + d.path("m.pt");
       },
       2,
       {"changed.pt", "is damaged", "CRC"},
       {"m.pt"}},
  };
}

std::vector<Row> eval_rows() {
  return {
      {"eval --checkpoint truncated",
       [](const TempDir& d) {
         return "eval --checkpoint " + truncated_checkpoint(d) + " --out " + d.path("e");
       },
       2,
       {"cut.pt", "cannot be read"},
       {"e"}},
      {"eval --checkpoint whose config does not fit its weights",
       [](const TempDir& d) {
         return "eval --checkpoint " + wrong_shape_checkpoint(d) + " --out " + d.path("e");
       },
       2,
       {"changed.pt", "weights"},
       {"e"}},
      {"eval --checkpoint whose weights hold NaN",
       [](const TempDir& d) {
         return "eval --checkpoint " + nan_checkpoint(d) + " --out " + d.path("e");
       },
       2,
       {"changed.pt", "weight", "holds NaN or Inf"},
       {"e"}},
      {"eval --run not a directory",
       [](const TempDir& d) { return "eval --run " + d.path("none") + " --out " + d.path("e"); },
       2,
       {"--run", "none", "not a run directory"},
       {"e"}},
      {"eval --run and --checkpoint both",
       [](const TempDir& d) {
         return "eval --run " + d.path() + " --checkpoint x.pt --out " + d.path("e");
       },
       2,
       {"not both"},
       {"e"}},
      {"eval --methods bogus",
       [](const TempDir& d) {
         return "eval -c configs/ci.yaml --methods static,bogus --out " + d.path("e");
       },
       2,
       {"bogus"},
       {"e"}},
      {"eval --split bogus",
       [](const TempDir& d) {
         return "eval -c configs/ci.yaml --methods static --split bogus --out " + d.path("e");
       },
       2,
       {"eval.split", "bogus"},
       {"e"}},
      {"eval --limit 0",
       [](const TempDir& d) { return "eval -c configs/ci.yaml --limit 0 --out " + d.path("e"); },
       2,
       {"--limit"},
       {"e"}},
      {"eval --framing nan",
       [](const TempDir& d) {
         return "eval -c configs/ci.yaml --methods static --framing nan --out " + d.path("e");
       },
       2,
       {"--framing", "nan"},
       {"e"}},
      {"eval --renderer bogus",
       [](const TempDir& d) {
         return "eval -c configs/ci.yaml --methods static --renderer bogus --out " + d.path("e");
       },
       2,
       {"--renderer", "bogus"},
       {"e"}},
  };
}

// skelmo sample: its checkpoint, asset, video and flags; --out is made only when all are good.
std::vector<Row> sample_rows() {
  auto sample = [](const TempDir& d, const std::string& checkpoint, const std::string& video,
                   const std::string& more = "") {
    return "sample --checkpoint " + checkpoint + " --asset " + shared().rig + " --video " + video +
           " --out " + d.path("o") + " --set run.threads=1 " + more;
  };
  auto flags = [sample](std::string more) {
    return [sample, more](const TempDir& d) {
      return sample(d, shared().checkpoint, shared().frames, more);
    };
  };
  return {
      {"sample --yaw nan", flags("--yaw nan"), 2, {"--yaw", "'nan' is not an angle"}, {"o"}},
      {"sample --guidance nan", flags("--guidance nan"), 2, {"guidance", "nan"}, {"o"}},
      {"sample --fps nan", flags("--fps nan"), 2, {"--fps", "nan"}, {"o"}},
      {"sample --max-frames -1", flags("--max-frames -1"), 2, {"--max-frames"}, {"o"}},
      {"sample --steps 0", flags("--steps 0"), 2, {"sample.steps"}, {"o"}},
      {"sample --fps 0.001: two frames are 48,000 at 24 fps",
       flags("--fps 0.001"),
       2,
       {"frames", "sample.max_video_frames"},
       {"o"}},
      {"sample --out an existing file",
       [sample](const TempDir& d) {
         d.write("o", "keep");
         return sample(d, shared().checkpoint, shared().frames);
       },
       2,
       {"{dir}/o"},
       {"o"}},
      {"sample --video missing",
       [sample](const TempDir& d) { return sample(d, shared().checkpoint, d.path("none.mp4")); },
       2,
       {"none.mp4", "no such video file"},
       {"o"}},
      {"sample --video not a video",
       [sample](const TempDir& d) {
         return sample(d, shared().checkpoint, d.write("junk.mp4", "not a video"));
       },
       2,
       {"junk.mp4", "cannot read as a video"},
       {"o"}},
      {"sample frames folder with a PNG claiming 60000 x 60000",
       [sample](const TempDir& d) {
         write_bytes(d.path("frames/0000.png"), png_header(60000, 60000));
         return sample(d, shared().checkpoint, d.path("frames"));
       },
       2,
       {"0000.png", "60000"},
       {"o"}},
      {"sample --asset a directory",
       [](const TempDir& d) {
         return "sample --checkpoint " + shared().checkpoint + " --asset " + d.path() +
                " --video " + shared().frames + " --out " + d.path("o");
       },
       2,
       {"not a regular file"},
       {"o"}},
      {"sample --checkpoint truncated",
       [sample](const TempDir& d) { return sample(d, truncated_checkpoint(d), shared().frames); },
       2,
       {"cut.pt", "cannot be read"},
       {"o"}},
      {"sample --checkpoint whose config does not fit its weights",
       [sample](const TempDir& d) { return sample(d, wrong_shape_checkpoint(d), shared().frames); },
       2,
       {"changed.pt", "weights"},
       {"o"}},
      {"sample --checkpoint whose weights hold NaN",
       [sample](const TempDir& d) { return sample(d, nan_checkpoint(d), shared().frames); },
       2,
       {"changed.pt", "weight", "holds NaN or Inf"},
       {"o"}},
  };
}

// skelmo bench and info --model.
std::vector<Row> bench_rows() {
  auto run_dir = [](const TempDir& d) {
    return " --set run.dir=" + d.path("runs") + " --set run.name=b";
  };
  return {
      {"bench matmul --sizes 0",
       [run_dir](const TempDir& d) { return "bench matmul --sizes 0" + run_dir(d); },
       2,
       {"--sizes"},
       {"runs"}},
      {"bench matmul --seconds nan",
       [run_dir](const TempDir& d) { return "bench matmul --sizes 8 --seconds nan" + run_dir(d); },
       2,
       {"--seconds", "nan"},
       {"runs"}},
      {"bench render --sizes 16,0",
       [run_dir](const TempDir& d) { return "bench render --sizes 16,0" + run_dir(d); },
       2,
       {"--sizes: 0 must be in [1, data.max_render_size]"},
       {"runs"}},
      {"bench model --joints 0",
       [run_dir](const TempDir& d) { return "bench model --joints 0" + run_dir(d); },
       2,
       {"--joints"},
       {"runs"}},
      {"bench sample --joints 1",
       [run_dir](const TempDir& d) { return "bench sample --joints 1" + run_dir(d); },
       2,
       {"--joints"},
       {"runs"}},
      {"bench data --count 0",
       [run_dir](const TempDir& d) { return "bench data --count 0" + run_dir(d); },
       2,
       {"--count"},
       {"runs"}},
      {"info --model with model.dim 0",
       [](const TempDir&) { return std::string("info --model --set model.dim=0"); },
       2,
       {"model.dim"}},
      {"info --model with heads that do not divide dim",
       [](const TempDir&) {
         return std::string("info --model --set model.dim=30 --set model.heads=4");
       },
       2,
       {"model.dim", "model.heads"}},
  };
}

// ---- running the table ----

// What a path was before the run: absent, a folder, or a file with its bytes.
struct Snapshot {
  bool exists = false, folder = false;
  std::string bytes;
};

Snapshot snapshot(const std::string& path) {
  Snapshot s;
  std::error_code ec;
  s.exists = fs::exists(fs::symlink_status(path, ec));
  s.folder = fs::is_directory(path, ec);
  if (s.exists && !s.folder) s.bytes = read_file(path);
  return s;
}

// Files a run left under a temporary name (write_atomic_with's `<name>.tmp<pid>`).
std::vector<std::string> temporaries(const std::string& dir) {
  std::vector<std::string> found;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != decltype(it)();
       it.increment(ec))
    if (it->path().filename().string().find(".tmp") != std::string::npos)
      found.push_back(it->path().string());
  return found;
}

// A library reader's answer as the binary would give it.
Run run_library(const Row& row, const std::string& input) {
  try {
    row.library(input);
    return {0, "", ""};
  } catch (const skelmo::InputError& e) {
    return {2, "", std::string("skelmo: error: ") + e.what() + "\n"};
  } catch (const std::exception& e) {
    return {1, "", std::string("skelmo: failed: ") + e.what() + "\n"};
  }
}

std::string trimmed(std::string text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  return text;
}

std::string replaced_dir(std::string word, const TempDir& dir) {
  std::string root = dir.path();
  if (!root.empty() && root.back() == '/') root.pop_back();
  const size_t at = word.find("{dir}");
  if (at != std::string::npos) word.replace(at, 5, root);
  return word;
}

std::vector<Row> all_rows() {
  std::vector<Row> rows;
  for (auto part :
       {asset_access_rows, asset_field_rows, asset_path_rows, info_flag_rows, bvh_rows,
        config_file_rows, config_set_rows, zoo_rows, render_import_rows, dataset_build_rows,
        dataset_stats_rows, checkpoint_rows, eval_rows, sample_rows, bench_rows})
    for (Row& row : part()) rows.push_back(std::move(row));
  return rows;
}

// One row's run: its folder, input, snapshots and result.
struct Trial {
  std::unique_ptr<TempDir> dir;
  std::string input;
  std::vector<Snapshot> before;
  Run result{0, "", ""};
  bool skipped = false;
};

void check(const Row& row, const Trial& t) {
  INFO("row '" << row.name << "': skelmo " << t.input << "\nexit " << t.result.code
               << ", stderr: " << t.result.err);
  const int code = t.result.code;
  if (!row.known_open.empty()) {  // only: no crash, no hang
    CHECK((code == 0 || code == 1 || code == 2));
    if (code == row.code)
      WARN("known_open row '" << row.name << "' exits " << code
                              << " now: check its words and lift known_open if it is fixed");
    return;
  }
  CHECK(code == row.code);
  for (const std::string& word : row.words)
    CHECK_THAT(t.result.err, Catch::Matchers::Contains(replaced_dir(word, *t.dir)));
  // One line besides the log's ("[15:04:18] [area] ..."), and it is the last.
  const std::string err = trimmed(t.result.err);
  std::vector<std::string> lines;
  std::istringstream in(err);
  for (std::string line; std::getline(in, line);)
    if (!(line.size() > 10 && line[0] == '[' && line[9] == ']')) lines.push_back(line);
  CHECK(lines.size() == 1);
  const size_t last = err.rfind('\n');
  CHECK(err.substr(last == std::string::npos ? 0 : last + 1) ==
        (lines.empty() ? "" : lines.back()));
  for (size_t k = 0; k < row.untouched.size(); ++k) {
    INFO("untouched: " << row.untouched[k]);
    const Snapshot after = snapshot(t.dir->path(row.untouched[k]));
    CHECK(after.exists == t.before[k].exists);
    CHECK(after.folder == t.before[k].folder);
    CHECK(after.bytes == t.before[k].bytes);
  }
  CHECK(temporaries(t.dir->path()).empty());
}

}  // namespace

TEST_CASE("bad input: every reader and command, one table, one line and exit 2 each",
          "[cli][bad_input][slow]") {
  const std::vector<Row> rows = all_rows();
  CHECK(rows.size() >= 60);
  shared();
  std::vector<Trial> trials(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {  // make every input, in this thread
    INFO("making row '" << rows[i].name << "'");
    Trial& t = trials[i];
    t.dir = std::make_unique<TempDir>();
    t.skipped = rows[i].needs_non_root && ::geteuid() == 0;
    if (t.skipped) continue;
    t.input = rows[i].make(*t.dir);
    for (const std::string& p : rows[i].untouched) t.before.push_back(snapshot(t.dir->path(p)));
  }
  // The processes, a few at a time (each is mostly LibTorch's start); `timeout` turns a hang
  // into exit 124.
  std::vector<std::future<Run>> running(rows.size());
  const size_t kAtOnce = 3;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (i >= kAtOnce && running[i - kAtOnce].valid()) running[i - kAtOnce].wait();
    if (trials[i].skipped) continue;
    if (rows[i].library) {
      trials[i].result = run_library(rows[i], trials[i].input);
      continue;
    }
    running[i] = std::async(std::launch::async, [command = trials[i].input] {
      return run_command("timeout 60 " + std::string(SKELMO_BINARY) + " " + command);
    });
  }
  for (size_t i = 0; i < rows.size(); ++i)
    if (running[i].valid()) trials[i].result = running[i].get();
  for (size_t i = 0; i < rows.size(); ++i) {
    if (trials[i].skipped) {
      WARN("row '" << rows[i].name << "' skipped: running as root, which reads any file");
      continue;
    }
    check(rows[i], trials[i]);
  }
}
