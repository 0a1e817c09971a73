#include "skelmo/asset/bvh.h"

#include <cctype>
#include <cmath>
#include <functional>
#include <iomanip>
#include <sstream>

#include "skelmo/core/error.h"
#include "skelmo/core/files.h"
#include "skelmo/core/limits.h"

namespace skelmo {
namespace {

constexpr float kDegrees = 180.0f / float(M_PI);

bool known_channel(const std::string& name) {
  for (const char* c :
       {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"})
    if (name == c) return true;
  return false;
}

Eigen::Matrix3f rotation_of(const Eigen::Matrix4f& m) {
  return Transform::from_matrix(m).rotation.toRotationMatrix();
}

}  // namespace

std::string bvh_text(const Skeleton& skeleton, const Motion& motion, const BvhOptions& options) {
  const int J = skeleton.num_joints();
  const auto rest = skeleton.rest_global();
  const auto children = skeleton.children();
  std::ostringstream out;
  out << std::fixed << std::setprecision(6);
  out << "HIERARCHY\n";
  auto offset_of = [&](int j) -> Eigen::Vector3f {
    const int p = skeleton.parents[j];
    const Eigen::Vector3f pj = rest[j].topRightCorner<3, 1>();
    return options.scale * (p < 0 ? pj : Eigen::Vector3f(pj - rest[p].topRightCorner<3, 1>()));
  };
  // Depth-first; joints are topological, so recursion over children visits every joint once.
  std::vector<int> order;
  std::function<void(int, int)> write = [&](int j, int depth) {
    const std::string pad(2 * depth, ' ');
    order.push_back(j);
    std::string name = skeleton.names[j];  // BVH names are one word
    for (char& c : name)
      if (std::isspace(static_cast<unsigned char>(c)) || c == '{' || c == '}') c = '_';
    out << pad << (depth == 0 ? "ROOT " : "JOINT ") << name << "\n" << pad << "{\n";
    const Eigen::Vector3f o = offset_of(j);
    out << pad << "  OFFSET " << o.x() << " " << o.y() << " " << o.z() << "\n";
    out << pad << "  CHANNELS " << (depth == 0 ? "6 Xposition Yposition Zposition " : "3 ")
        << "Zrotation Xrotation Yrotation\n";
    for (int c : children[j]) write(c, depth + 1);
    if (children[j].empty()) {
      // The end site continues the incoming bone (half its length) so leaf bones have a length.
      Eigen::Vector3f end =
          depth == 0 ? Eigen::Vector3f(0, 0.1f * options.scale, 0) : Eigen::Vector3f(0.5f * o);
      if (end.norm() < 1e-6f) end = Eigen::Vector3f(0, 0.05f * options.scale, 0);
      out << pad << "  End Site\n"
          << pad << "  {\n"
          << pad << "    OFFSET " << end.x() << " " << end.y() << " " << end.z() << "\n"
          << pad << "  }\n";
    }
    out << pad << "}\n";
  };
  write(0, 0);
  out << "MOTION\nFrames: " << motion.frames << "\nFrame Time: " << std::setprecision(8)
      << 1.0f / motion.fps << "\n"
      << std::setprecision(6);
  std::vector<Eigen::Matrix3f> rest_rotation(J);
  for (int j = 0; j < J; ++j) rest_rotation[j] = rotation_of(rest[j]);
  for (int f = 0; f < motion.frames; ++f) {
    const auto g = global_transforms(skeleton, motion, f);
    // BVH global rotation: the joint's rotation relative to its rest orientation.
    std::vector<Eigen::Matrix3f> b(J);
    for (int j = 0; j < J; ++j) b[j] = rotation_of(g[j]) * rest_rotation[j].transpose();
    bool first = true;
    for (int j : order) {
      const int p = skeleton.parents[j];
      const Eigen::Matrix3f local = p < 0 ? b[j] : Eigen::Matrix3f(b[p].transpose() * b[j]);
      const Eigen::Vector3f zxy = local.eulerAngles(2, 0, 1) * kDegrees;
      if (p < 0) {
        const Eigen::Vector3f pos = options.scale * g[j].topRightCorner<3, 1>();
        out << pos.x() << " " << pos.y() << " " << pos.z();
        first = false;
      }
      out << (first ? "" : " ") << zxy[0] << " " << zxy[1] << " " << zxy[2];
      first = false;
    }
    out << "\n";
  }
  return out.str();
}

void write_bvh(const std::string& path, const Skeleton& skeleton, const Motion& motion,
               const BvhOptions& options) {
  write_file_atomic(path, bvh_text(skeleton, motion, options));
}

namespace {

struct BvhJoint {
  Eigen::Vector3f offset = Eigen::Vector3f::Zero();
  std::vector<std::string> channels;
};

// Each value is at least a digit and a separator: a Frames count the text cannot hold is refused
// before [L, J, 3] is allocated (fuzz_bvh: "Frames: 183318330" in 79 bytes asked for 2 GB), and
// every joint must consume values, so that L * J stays within the text (`left` bytes after the
// MOTION header).
void check_frame_count(const std::vector<BvhJoint>& joints, const std::vector<std::string>& names,
                       int frames, size_t left, const std::string& where) {
  const auto fail = [&](const std::string& what) { throw InputError(where + ": " + what); };
  if (joints.empty()) fail("no ROOT joint");
  size_t channels = 0;
  for (size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].channels.empty()) fail("joint '" + names[j] + "' has no CHANNELS");
    channels += joints[j].channels.size();
  }
  if (size_t(frames) * channels > (left + 1) / 2)
    fail("Frames: " + std::to_string(frames) + " needs " +
         std::to_string(size_t(frames) * channels) + " values; the " + std::to_string(left) +
         " bytes after the header cannot hold them");
  if (frames > limits().clip_frames)
    fail("Frames: " + std::to_string(frames) + ", more than the run.limits.clip_frames limit of " +
         std::to_string(limits().clip_frames));
}

}  // namespace

BvhClip read_bvh_text(const std::string& text, const std::string& where) {
  std::istringstream in(text);
  std::string word;
  BvhClip clip;
  std::vector<BvhJoint> joints;
  std::vector<int> stack;  // open joints (-1 for an End Site)
  auto fail = [&](const std::string& what) { throw InputError(where + ": " + what); };
  if (!(in >> word) || word != "HIERARCHY") fail("expected HIERARCHY");
  while (in >> word && word != "MOTION") {
    if (word == "ROOT" || word == "JOINT") {
      std::string name;
      in >> name;
      int parent = -1;
      for (auto it = stack.rbegin(); it != stack.rend(); ++it)
        if (*it >= 0) {
          parent = *it;
          break;
        }
      clip.names.push_back(name);
      clip.parents.push_back(parent);
      joints.push_back({});
      stack.push_back(int(joints.size()) - 1);
    } else if (word == "End") {
      in >> word;  // Site
      stack.push_back(-1);
    } else if (word == "OFFSET") {
      Eigen::Vector3f o;
      in >> o.x() >> o.y() >> o.z();
      if (!stack.empty() && stack.back() >= 0) joints[stack.back()].offset = o;
    } else if (word == "CHANNELS") {
      int n = 0;
      in >> n;
      if (stack.empty() || stack.back() < 0 || n < 0 || n > 6) fail("bad CHANNELS");
      for (int i = 0; i < n; ++i) {
        in >> word;
        if (!known_channel(word))
          fail("joint '" + clip.names[size_t(stack.back())] + "': unknown channel '" + word +
               "' (known: X/Y/Z position and rotation)");
        joints[stack.back()].channels.push_back(word);
      }
    } else if (word == "}") {
      if (stack.empty()) fail("unbalanced '}'");
      stack.pop_back();
    } else if (word != "{") {
      fail("unexpected '" + word + "'");
    }
  }
  int frames = 0;
  float frame_time = 0;
  in >> word >> frames >> word >> word >> frame_time;  // Frames: N  Frame Time: T
  if (!in || frames < 0 || !(frame_time > 0)) fail("bad MOTION header");
  clip.fps = 1 / frame_time;
  const int J = int(joints.size());
  check_frame_count(joints, clip.names, frames,
                    text.size() - std::min(text.size(), size_t(in.tellg())), where);
  clip.positions.frames = frames;
  clip.positions.joints = J;
  clip.positions.xyz.resize(size_t(frames) * J * 3);
  for (int f = 0; f < frames; ++f) {
    std::vector<Eigen::Matrix4f> global(J);
    for (int j = 0; j < J; ++j) {
      Eigen::Matrix4f local = Eigen::Matrix4f::Identity();
      local.topRightCorner<3, 1>() = joints[j].offset;
      Eigen::Matrix3f r = Eigen::Matrix3f::Identity();
      for (const auto& ch : joints[j].channels) {
        float v;
        if (!(in >> v)) fail("frame " + std::to_string(f) + ": too few values");
        const float a = v / kDegrees;
        if (ch == "Xposition") local(0, 3) = v;
        if (ch == "Yposition") local(1, 3) = v;
        if (ch == "Zposition") local(2, 3) = v;
        if (ch == "Xrotation")
          r = r * Eigen::AngleAxisf(a, Eigen::Vector3f::UnitX()).toRotationMatrix();
        if (ch == "Yrotation")
          r = r * Eigen::AngleAxisf(a, Eigen::Vector3f::UnitY()).toRotationMatrix();
        if (ch == "Zrotation")
          r = r * Eigen::AngleAxisf(a, Eigen::Vector3f::UnitZ()).toRotationMatrix();
      }
      local.topLeftCorner<3, 3>() = r;
      const int p = clip.parents[j];
      global[j] = p < 0 ? local : Eigen::Matrix4f(global[p] * local);
      clip.positions.at(f, j) = global[j].topRightCorner<3, 1>();
    }
  }
  return clip;
}

}  // namespace skelmo
