#pragma once
// Builds small glTF files in code for the asset tests: accessors over one binary buffer, nodes,
// skins, meshes, animations, written as .gltf (buffer embedded as a data URI, or external .bin)
// or .glb. Fields are plain nlohmann::json, so tests can also break files on purpose.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace skelmo::test {

inline std::string base64(const std::vector<unsigned char>& data) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < data.size(); i += 3) {
    uint32_t n = uint32_t(data[i]) << 16;
    if (i + 1 < data.size()) n |= uint32_t(data[i + 1]) << 8;
    if (i + 2 < data.size()) n |= data[i + 2];
    out += table[(n >> 18) & 63];
    out += table[(n >> 12) & 63];
    out += i + 1 < data.size() ? table[(n >> 6) & 63] : '=';
    out += i + 2 < data.size() ? table[n & 63] : '=';
  }
  return out;
}

struct GltfBuilder {
  nlohmann::json doc;
  std::vector<unsigned char> bin;

  GltfBuilder() {
    doc["asset"] = {{"version", "2.0"}};
    doc["scene"] = 0;
    doc["scenes"] = nlohmann::json::array({{{"nodes", nlohmann::json::array()}}});
    doc["nodes"] = nlohmann::json::array();
  }

  int add_view(const void* bytes, size_t size, int target = 0) {
    while (bin.size() % 4) bin.push_back(0);
    nlohmann::json view = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", size}};
    if (target) view["target"] = target;
    const auto* p = static_cast<const unsigned char*>(bytes);
    bin.insert(bin.end(), p, p + size);
    doc["bufferViews"].push_back(view);
    return int(doc["bufferViews"].size()) - 1;
  }
  // A float accessor (SCALAR, VEC2, VEC3, VEC4, MAT4) in its own buffer view.
  int add_floats(const std::vector<float>& values, const std::string& type, bool min_max = false,
                 int target = 0) {
    const int width = type == "SCALAR" ? 1
                      : type == "VEC2" ? 2
                      : type == "VEC3" ? 3
                      : type == "VEC4" ? 4
                                       : 16;
    nlohmann::json a = {{"bufferView", add_view(values.data(), values.size() * 4, target)},
                        {"componentType", 5126},
                        {"count", values.size() / width},
                        {"type", type}};
    if (min_max) {
      std::vector<float> lo(width, 1e30f), hi(width, -1e30f);
      for (size_t i = 0; i < values.size(); ++i) {
        lo[i % width] = std::min(lo[i % width], values[i]);
        hi[i % width] = std::max(hi[i % width], values[i]);
      }
      a["min"] = lo;
      a["max"] = hi;
    }
    doc["accessors"].push_back(a);
    return int(doc["accessors"].size()) - 1;
  }
  int add_u16(const std::vector<uint16_t>& values, const std::string& type, int target) {
    const int width = type == "SCALAR" ? 1 : 4;
    doc["accessors"].push_back({{"bufferView", add_view(values.data(), values.size() * 2, target)},
                                {"componentType", 5123},
                                {"count", values.size() / width},
                                {"type", type}});
    return int(doc["accessors"].size()) - 1;
  }
  int add_node(const nlohmann::json& node, int parent = -1) {
    doc["nodes"].push_back(node);
    const int n = int(doc["nodes"].size()) - 1;
    if (parent < 0)
      doc["scenes"][0]["nodes"].push_back(n);
    else
      doc["nodes"][parent]["children"].push_back(n);
    return n;
  }
  // An animation with one sampler per channel: {node, path, times, values, interpolation}.
  struct Channel {
    int node;
    std::string path;
    std::vector<float> times, values;
    std::string interpolation = "LINEAR";
  };
  void add_animation(const std::string& name, const std::vector<Channel>& channels) {
    nlohmann::json anim = {{"name", name}};
    for (const auto& c : channels) {
      const int input = add_floats(c.times, "SCALAR", true);
      const int output = add_floats(c.values, c.path == "rotation" ? "VEC4" : "VEC3");
      anim["samplers"].push_back(
          {{"input", input}, {"output", output}, {"interpolation", c.interpolation}});
      anim["channels"].push_back({{"sampler", anim["samplers"].size() - 1},
                                  {"target", {{"node", c.node}, {"path", c.path}}}});
    }
    doc["animations"].push_back(anim);
  }

  std::vector<unsigned char> padded_bin() const {
    auto b = bin;
    while (b.size() % 4) b.push_back(0);
    return b;
  }
  // glTF JSON with the buffer as a data URI (or as `bin_uri`, written next to it by write()).
  std::string gltf_text(const std::string& bin_uri = "") const {
    nlohmann::json d = doc;
    const auto b = padded_bin();
    d["buffers"] = nlohmann::json::array(
        {{{"byteLength", b.size()},
          {"uri",
           bin_uri.empty() ? "data:application/octet-stream;base64," + base64(b) : bin_uri}}});
    return d.dump();
  }
  std::vector<unsigned char> glb() const {
    nlohmann::json d = doc;
    const auto b = padded_bin();
    d["buffers"] = nlohmann::json::array({{{"byteLength", b.size()}}});
    std::string json = d.dump();
    while (json.size() % 4) json += ' ';
    std::vector<unsigned char> out;
    auto u32 = [&](uint32_t v) {
      for (int i = 0; i < 4; ++i) out.push_back((v >> (8 * i)) & 255);
    };
    out.insert(out.end(), {'g', 'l', 'T', 'F'});
    u32(2);
    u32(uint32_t(12 + 8 + json.size() + 8 + b.size()));
    u32(uint32_t(json.size()));
    u32(0x4E4F534A);  // JSON
    out.insert(out.end(), json.begin(), json.end());
    u32(uint32_t(b.size()));
    u32(0x004E4942);  // BIN
    out.insert(out.end(), b.begin(), b.end());
    return out;
  }
  // Writes `path` (.glb, or .gltf with the buffer embedded; `external_bin`: a .bin next to it).
  std::string write(const std::string& path, bool external_bin = false) const {
    std::ofstream out(path, std::ios::binary);
    if (path.size() > 4 && path.substr(path.size() - 4) == ".glb") {
      const auto bytes = glb();
      out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    } else if (external_bin) {
      const std::string bin_path = path.substr(0, path.rfind('.')) + ".bin";
      const std::string name = bin_path.substr(bin_path.rfind('/') + 1);
      out << gltf_text(name);
      std::ofstream b(bin_path, std::ios::binary);
      const auto data = padded_bin();
      b.write(reinterpret_cast<const char*>(data.data()), std::streamsize(data.size()));
    } else {
      out << gltf_text();
    }
    return path;
  }
};

}  // namespace skelmo::test
