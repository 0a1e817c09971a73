#include "skelmo/zeroad/formats.h"

#include <cmath>
#include <cstring>

#include "skelmo/core/error.h"

namespace skelmo::zeroad {

Eigen::Matrix4f BoneState::matrix() const {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.topLeftCorner<3, 3>() = rotation.normalized().toRotationMatrix();
  m.topRightCorner<3, 1>() = translation;
  return m;
}

namespace {

// Reads little-endian fields, checking each against the bytes left (x86 and ARM are little-endian,
// so a field is a memcpy).
class Reader {
 public:
  Reader(const std::string& bytes, const std::string& where) : bytes_(bytes), where_(where) {}

  void need(size_t count, size_t each, const char* field) const {
    if (each != 0 && count > (bytes_.size() - pos_) / each)
      throw InputError(where_ + ": " + field + " " + std::to_string(count) + " needs " +
                       std::to_string(count) + " x " + std::to_string(each) + " bytes, " +
                       std::to_string(bytes_.size() - pos_) + " left");
  }
  template <class T>
  T get(const char* field) {
    need(1, sizeof(T), field);
    T value;
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  float real(const char* field) {
    const float value = get<float>(field);
    if (!std::isfinite(value)) throw InputError(where_ + ": " + field + " is not finite");
    return value;
  }
  Eigen::Vector3f vec3(const char* field) {
    const float x = real(field), y = real(field), z = real(field);
    return {x, y, z};
  }
  BoneState bone_state(const char* field) {
    BoneState s;
    s.translation = vec3(field);
    const float x = real(field), y = real(field), z = real(field), w = real(field);
    s.rotation = Eigen::Quaternionf(w, x, y, z);
    if (s.rotation.norm() < 1e-6f) throw InputError(where_ + ": " + field + " has a zero rotation");
    s.rotation.normalize();
    return s;
  }
  std::string text(const char* field) {
    const auto length = get<uint32_t>(field);
    need(length, 1, field);
    std::string s = bytes_.substr(pos_, length);
    pos_ += length;
    return s;
  }
  // The 12-byte header: magic, version, data size (= file size - 12).
  uint32_t header(const char* magic) {
    need(12, 1, "header");
    if (bytes_.compare(0, 4, magic) != 0)
      throw InputError(where_ + ": not a " + std::string(magic, 4) + " file (magic bytes)");
    pos_ = 4;
    const auto version = get<uint32_t>("version");
    const auto size = get<uint32_t>("data_size");
    if (size != bytes_.size() - 12)
      throw InputError(where_ + ": data_size " + std::to_string(size) + " but the file holds " +
                       std::to_string(bytes_.size() - 12) + " bytes after the header");
    return version;
  }
  bool done() const { return pos_ == bytes_.size(); }
  const std::string& where() const { return where_; }

 private:
  const std::string& bytes_;
  const std::string& where_;
  size_t pos_ = 0;
};

class Writer {
 public:
  template <class T>
  void put(T value) {
    out_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void bone_state(const BoneState& s) {
    for (float v : {s.translation.x(), s.translation.y(), s.translation.z(), s.rotation.x(),
                    s.rotation.y(), s.rotation.z(), s.rotation.w()})
      put(v);
  }
  void text(const std::string& s) {
    put(uint32_t(s.size()));
    out_ += s;
  }
  std::string finish(const char* magic, uint32_t version) const {
    std::string file(magic, 4);
    file.append(reinterpret_cast<const char*>(&version), 4);
    const auto size = uint32_t(out_.size());
    file.append(reinterpret_cast<const char*>(&size), 4);
    return file + out_;
  }

 private:
  std::string out_;
};

constexpr size_t kBoneStateBytes = 7 * 4;

}  // namespace

Pmd read_pmd(const std::string& bytes, const std::string& where) {
  Reader r(bytes, where);
  const auto version = r.header("PSMD");
  if (version != 4)
    throw InputError(where + ": PMD version " + std::to_string(version) + " (reads version 4)");
  Pmd pmd;
  const auto V = r.get<uint32_t>("numVertices");
  const auto uv_sets = r.get<uint32_t>("numTexCoords");
  if (uv_sets < 1 || uv_sets > 8)
    throw InputError(where + ": numTexCoords " + std::to_string(uv_sets) + " (allowed: 1-8)");
  pmd.uv_sets = int(uv_sets);
  r.need(V, 24 + 8 * uv_sets + 20, "numVertices");
  pmd.vertices.resize(V);
  for (auto& v : pmd.vertices) {
    v.position = r.vec3("vertex position");
    v.normal = r.vec3("vertex normal");
    for (uint32_t k = 0; k < uv_sets; ++k) {
      const float s = r.real("vertex uv"), t = r.real("vertex uv");
      if (k == 0) v.uv = {s, t};
    }
    for (auto& b : v.bones) b = r.get<uint8_t>("vertex bones");
    for (auto& w : v.weights) w = r.real("vertex weights");
  }
  const auto F = r.get<uint32_t>("numFaces");
  r.need(F, 6, "numFaces");
  pmd.faces.resize(F);
  for (auto& f : pmd.faces)
    for (auto& i : f) {
      i = r.get<uint16_t>("face vertex");
      if (i >= V)
        throw InputError(where + ": face vertex " + std::to_string(i) + " of " + std::to_string(V) +
                         " vertices");
    }
  const auto B = r.get<uint32_t>("numBones");
  r.need(B, kBoneStateBytes, "numBones");
  if (B >= kNoBone)
    throw InputError(where + ": numBones " + std::to_string(B) + " (at most 254: u8 indices)");
  for (uint32_t b = 0; b < B; ++b) pmd.rest.push_back(r.bone_state("rest bone state"));
  for (const auto& v : pmd.vertices)
    for (auto b : v.bones)
      if (b != kNoBone && b >= B)
        throw InputError(where + ": vertex bone " + std::to_string(b) + " of " + std::to_string(B) +
                         " bones");
  const auto P = r.get<uint32_t>("numPropPoints");
  r.need(P, 4 + kBoneStateBytes + 1, "numPropPoints");
  for (uint32_t p = 0; p < P; ++p) {
    PmdPropPoint prop;
    prop.name = r.text("prop point name");
    prop.offset = r.bone_state("prop point");
    prop.bone = r.get<uint8_t>("prop point bone");
    pmd.props.push_back(prop);
  }
  if (!r.done()) throw InputError(where + ": bytes after the last prop point");
  return pmd;
}

Psa read_psa(const std::string& bytes, const std::string& where) {
  Reader r(bytes, where);
  const auto version = r.header("PSSA");
  if (version != 1)
    throw InputError(where + ": PSA version " + std::to_string(version) + " (reads version 1)");
  Psa psa;
  psa.name = r.text("name");
  psa.frame_length_ms = r.real("frameLength");
  const auto B = r.get<uint32_t>("numBones");
  const auto F = r.get<uint32_t>("numFrames");
  if (B == 0 || F == 0)
    throw InputError(where + ": " + std::to_string(B) + " bones x " + std::to_string(F) +
                     " frames (needs at least one of each)");
  if (uint64_t(B) * F > (bytes.size() / kBoneStateBytes))
    throw InputError(where + ": numBones x numFrames " + std::to_string(uint64_t(B) * F) +
                     " bone states do not fit in " + std::to_string(bytes.size()) + " bytes");
  psa.bones = int(B);
  psa.frames = int(F);
  psa.states.reserve(size_t(B) * F);
  for (size_t i = 0; i < size_t(B) * F; ++i) psa.states.push_back(r.bone_state("bone state"));
  if (!r.done()) throw InputError(where + ": bytes after the last bone state");
  return psa;
}

std::string write_pmd(const Pmd& pmd) {
  Writer w;
  w.put(uint32_t(pmd.vertices.size()));
  w.put(uint32_t(1));
  for (const auto& v : pmd.vertices) {
    for (float x : {v.position.x(), v.position.y(), v.position.z(), v.normal.x(), v.normal.y(),
                    v.normal.z(), v.uv.x(), v.uv.y()})
      w.put(x);
    for (auto b : v.bones) w.put(b);
    for (auto x : v.weights) w.put(x);
  }
  w.put(uint32_t(pmd.faces.size()));
  for (const auto& f : pmd.faces)
    for (auto i : f) w.put(i);
  w.put(uint32_t(pmd.rest.size()));
  for (const auto& s : pmd.rest) w.bone_state(s);
  w.put(uint32_t(pmd.props.size()));
  for (const auto& p : pmd.props) {
    w.text(p.name);
    w.bone_state(p.offset);
    w.put(p.bone);
  }
  return w.finish("PSMD", 4);
}

std::string write_psa(const Psa& psa) {
  Writer w;
  w.text(psa.name);
  w.put(psa.frame_length_ms);
  w.put(uint32_t(psa.bones));
  w.put(uint32_t(psa.frames));
  for (const auto& s : psa.states) w.bone_state(s);
  return w.finish("PSSA", 1);
}

}  // namespace skelmo::zeroad
