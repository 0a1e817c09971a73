#include "skelmo/data/sample.h"

#include <algorithm>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "skelmo/core/error.h"
#include "skelmo/core/json_number.h"
#include "skelmo/render/skinned.h"
#include "skelmo/render/views.h"

namespace skelmo::data {

nlohmann::json to_json(const SampleInfo& info) {
  return {{"id", info.id},
          {"category", info.category},
          {"motion", info.motion},
          {"source", info.source},
          {"species", info.species},
          {"seed", info.seed},
          {"split", to_string(info.split)},
          {"split_reason", info.split_reason},
          {"joints", info.joints},
          {"frames", info.frames},
          {"clip", info.clip},
          {"start_frame", info.start_frame},
          {"shard", info.shard},
          {"slot", info.slot}};
}

SampleInfo sample_info_from_json(const nlohmann::json& j) {
  SampleInfo info;
  try {
    info.id = j.at("id").get<std::string>();
    info.category = j.at("category").get<std::string>();
    info.motion = j.at("motion").get<std::string>();
    info.source = j.at("source").get<std::string>();
    info.species = j.value("species", "");  // datasets before imported characters have none
    info.seed = whole_number<uint64_t>(j.at("seed"), "sample record: seed");
    if (!enum_from_string(j.at("split").get<std::string>(), info.split))
      throw InputError("sample record: split " + j.at("split").dump() + " is not " +
                       enum_list<Split>());
    info.split_reason = j.at("split_reason").get<std::string>();
    const auto count = [&](const char* key) {
      return whole_number<int>(j.at(key), std::string("sample record: ") + key);
    };
    info.joints = count("joints");
    info.frames = count("frames");
    info.clip = j.contains("clip") ? count("clip") : -1;  // none before imported characters
    info.start_frame = count("start_frame");
    info.shard = count("shard");
    info.slot = count("slot");
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("sample record: ") + e.what());
  }
  return info;
}

void add_rest(Sample& sample, const Skeleton& skeleton, const SkinnedMesh& mesh,
              const RestOptions& options, uint64_t seed) {
  const int V = options.vertex_samples;
  sample.names = skeleton.names;
  sample.parents = skeleton.parents;
  sample.rest.clear();
  for (const Eigen::Vector3f& p : skeleton.rest_positions())
    sample.rest.insert(sample.rest.end(), {p.x(), p.y(), p.z()});
  const auto hops = hop_distances(skeleton, options.hop_cap);
  const auto relations = skelmo::relations(skeleton);
  sample.hops.assign(hops.begin(), hops.end());
  sample.relations.resize(relations.size());
  for (size_t i = 0; i < relations.size(); ++i) sample.relations[i] = uint8_t(relations[i]);

  // A fixed vertex subsample: a seeded permutation, cycled when the mesh has fewer vertices.
  std::vector<int32_t> order(size_t(mesh.num_vertices()));
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  sample.vertex_ids.resize(size_t(V));
  for (int i = 0; i < V; ++i) sample.vertex_ids[size_t(i)] = order[size_t(i) % order.size()];

  int K = 1;
  for (int32_t v : sample.vertex_ids)
    K = std::max(K, mesh.influence_offsets[size_t(v) + 1] - mesh.influence_offsets[size_t(v)]);
  sample.influences = K;
  sample.skin_joints.assign(size_t(V) * K, -1);
  sample.skin_weights.assign(size_t(V) * K, 0.0f);
  for (int i = 0; i < V; ++i) {
    const int v = sample.vertex_ids[size_t(i)];
    for (int k = mesh.influence_offsets[size_t(v)]; k < mesh.influence_offsets[size_t(v) + 1];
         ++k) {
      const size_t slot = size_t(i) * K + size_t(k - mesh.influence_offsets[size_t(v)]);
      sample.skin_joints[slot] = mesh.influence_joints[size_t(k)];
      sample.skin_weights[slot] = mesh.influence_weights[size_t(k)];
    }
  }

  const auto cameras = render::orbit_cameras(options.views, options.view_size);
  const render::ViewSet set = render::render_views(render::to_render_mesh(mesh), cameras);
  const size_t all = size_t(mesh.num_vertices());
  sample.views.clear();
  for (const cv::Mat& image : set.images)
    sample.views.push_back(encode_image(image, options.jpeg_quality));
  sample.projections.assign(size_t(options.views) * V * 2, 0.0f);
  sample.visible.assign(size_t(options.views) * V, 0);
  for (int n = 0; n < options.views; ++n)
    for (int i = 0; i < V; ++i) {
      const size_t v = size_t(sample.vertex_ids[size_t(i)]), dst = size_t(n) * V + size_t(i);
      sample.projections[2 * dst] = set.projections[2 * (n * all + v)];
      sample.projections[2 * dst + 1] = set.projections[2 * (n * all + v) + 1];
      sample.visible[dst] = set.visible[n * all + v];
    }
}

void add_motion(Sample& sample, const Skeleton& skeleton, const Motion& motion) {
  const JointPositions positions = joint_positions(skeleton, motion);
  sample.fps = motion.fps;
  sample.positions = positions.xyz;
  sample.rotations.clear();
  sample.rotations.reserve(motion.rotations.size() * 4);
  for (const Eigen::Quaternionf& q : motion.rotations)
    sample.rotations.insert(sample.rotations.end(), {q.x(), q.y(), q.z(), q.w()});
  sample.root_translations.clear();
  for (const Eigen::Vector3f& t : motion.root_translations)
    sample.root_translations.insert(sample.root_translations.end(), {t.x(), t.y(), t.z()});
}

void add_video(Sample& sample, const std::vector<cv::Mat>& frames, int jpeg_quality) {
  sample.video.clear();
  for (const cv::Mat& frame : frames) sample.video.push_back(encode_image(frame, jpeg_quality));
}

std::vector<uint8_t> encode_image(const cv::Mat& rgb, int jpeg_quality) {
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<uint8_t> bytes;
  cv::imencode(".jpg", bgr, bytes, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality});
  return bytes;
}

cv::Mat decode_image(const std::vector<uint8_t>& jpeg, const std::string& what) {
  const cv::Mat bgr = cv::imdecode(jpeg, cv::IMREAD_COLOR);
  if (bgr.empty()) throw InputError(what + ": cannot decode the stored image");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

}  // namespace skelmo::data
