#pragma once
// The one configuration of every SkelMo program (train, eval, sample, dataset, render, ...).
//
// Each field is listed once, in its section's `visit()`, with its YAML name, its default, a comment
// and its rule. That listing drives defaults, YAML reading (with file:line:col errors), dumping,
// `skelmo config --keys` and equality. Cross-field rules live in `validate()` (config.cpp).
// Nothing below the CLI sees YAML: programs get a typed `Config`.
#include <cstdint>
#include <string>
#include <vector>

#include "skelmo/core/enum.h"
#include "skelmo/core/rule.h"

namespace skelmo {

// A list of names (families, motions) in a config field.
using Names = std::vector<std::string>;

SKELMO_ENUM(Device, cpu, cuda, auto_)
SKELMO_ENUM(LogLevel, trace, debug, info, warn, error)
SKELMO_ENUM(Representation, global, relative, rest_offset, search_offset)
SKELMO_ENUM(TopologyBias, embedding, scalar)
SKELMO_ENUM(Backbone, conv, dinov2)
SKELMO_ENUM(FusionMode, bidirectional, one_way, none)
SKELMO_ENUM(Schedule, cosine, linear)
SKELMO_ENUM(Prediction, eps, x0, v)
SKELMO_ENUM(Objective, diffusion, regression)
SKELMO_ENUM(Sampler, ddpm, ddim)
SKELMO_ENUM(StartHeading, front, search)
SKELMO_ENUM(Split, train, val, test)
SKELMO_ENUM(EvalSource, zoo, real)

namespace detail {
// Sets every field to its declared default; used by the section constructors.
struct DefaultSetter {
  template <class T, class D>
  void operator()(const char*, T& field, const D& def, const char*, const Rule& = {}) {
    field = T(def);
  }
  template <class S>
  void section(const char*, S& sub, const char*) {
    sub.visit(*this);
  }
};
}  // namespace detail

#define SKELMO_SECTION_DEFAULTS(Name) \
  Name() {                            \
    detail::DefaultSetter setter;     \
    visit(setter);                    \
  }

// Bounds on what a program reads, checked before anything is allocated for it: a hostile or broken
// file is refused naming the limit. Process-wide (core/limits.h); the joint, vertex and video-frame
// limits are data.max_joints, data.max_vertices and sample.max_video_frames.
struct LimitsConfig {
  int64_t file_bytes, json_depth, clip_frames, image_side;
  double video_gib;
  SKELMO_SECTION_DEFAULTS(LimitsConfig)
  template <class V>
  void visit(V& v) {
    v("file_bytes", file_bytes, int64_t(2) << 30,
      "largest file an asset is or refers to (GLB, glTF buffer, texture); 2 GiB, rigs are MBs",
      in_range(1, 1e12));
    v("json_depth", json_depth, 64, "deepest nesting of a glTF's JSON (glTF nests about 6)",
      in_range(8, 256));
    v("clip_frames", clip_frames, 1000000,
      "longest animation clip (glTF, BVH) in frames at its rate: a day at 12 fps",
      in_range(1, 1e8));
    v("image_side", image_side, 16384,
      "largest side in pixels of an image an asset holds (an 8K frame is 7,680)",
      in_range(16, 32768));
    v("video_gib", video_gib, 4.0, "most memory the frames of one rendered video may take, GiB",
      in_open_closed(0.0, 256.0));
  }
};

struct RunConfig {
  std::string name, dir;
  int64_t seed, threads;
  Device device;
  LogLevel log_level;
  LimitsConfig limits;
  SKELMO_SECTION_DEFAULTS(RunConfig)
  template <class V>
  void visit(V& v) {
    v("name", name, "", "run directory name under run.dir; empty: <command>-<date>-<time>");
    v("dir", dir, "runs", "folder that holds run directories");
    v("seed", seed, 0, "seed of every random choice (data order, noise, init)", at_least(0));
    v("threads", threads, 0, "CPU threads for torch and BLAS; 0 = all cores", at_least(0));
    v("device", device, Device::auto_, "compute device; auto = cuda when available");
    v("log_level", log_level, LogLevel::info, "console and run-log verbosity");
    v.section("limits", limits, "bounds on the files and videos read (hostile input)");
  }
};

struct DataConfig {
  std::string root;
  Names test_families, val_families, test_motions;
  double val_fraction;
  int64_t zoo_count, shard_size, jpeg_quality, workers;
  int64_t fps, frames, image_size, views, view_size, vertex_samples, max_joints, max_vertices,
      max_render_size;
  double topology_augment, heading_error;
  bool clip_tracks;
  std::string real_root;
  int64_t real_count;
  Names real_test_species, real_val_species;
  double real_test_fraction, real_proportions;
  double view_share, view_max_elevation, view_max_framing;
  SKELMO_SECTION_DEFAULTS(DataConfig)
  template <class V>
  void visit(V& v) {
    v("root", root, "datasets/zoo", "dataset folder written by `skelmo dataset build`");
    v("zoo_count", zoo_count, 2000, "zoo samples `skelmo dataset build` makes (--count)",
      in_range(0, 100000000));
    v("shard_size", shard_size, 64, "samples per shard file (the unit of resuming a build)",
      in_range(1, 100000));
    v("test_families", test_families, Names{"spider", "fish"},
      "zoo families held out for the test split (paper Sec. 5: unseen categories)");
    v("val_families", val_families, Names{"insect"},
      "zoo families held out for the val split (unseen categories to choose models on)");
    v("test_motions", test_motions, Names{"jump"},
      "motion kinds held out for the test split (unseen motions of seen families)");
    v("val_fraction", val_fraction, 0.05,
      "share of the remaining characters held out for val (unseen characters, seen families)",
      in_range(0.0, 0.5));
    v("jpeg_quality", jpeg_quality, 90, "JPEG quality of stored video frames and views",
      in_range(10, 100));
    v("workers", workers, 1, "loader threads that read and collate batches ahead", in_range(0, 64));
    v("fps", fps, 24, "clips are resampled to this frame rate before windows are cut",
      in_range(1, 240));
    v("frames", frames, 40, "window length L in frames (paper: at most 40)", in_range(1, 256));
    v("image_size", image_size, 128, "driving-video frame side in pixels (square)",
      in_range(16, 1024));
    v("views", views, 6, "static views N of the rest mesh for texture injection", in_range(1, 32));
    v("view_size", view_size, 128, "static-view image side in pixels", in_range(16, 1024));
    v("vertex_samples", vertex_samples, 1024, "fixed vertex subsample V for skin weights",
      in_range(1, 65536));
    v("max_joints", max_joints, 64, "assets with more joints are rejected", in_range(1, 1024));
    v("max_vertices", max_vertices, 500000, "assets with more vertices are rejected",
      in_range(1, 50000000));
    v("max_render_size", max_render_size, 2048, "largest frame side `skelmo render` accepts",
      in_range(16, 16384));
    v("topology_augment", topology_augment, 0.0,
      "probability that a training sample's skeleton is augmented (joints removed or inserted)",
      in_range(0.0, 1.0));
    v("heading_error", heading_error, 0.0,
      "probability that a training sample's model is told the wrong start heading, as the "
      "sampler's search gets it wrong (sample.start_heading = search): the body mirrored (-h) or "
      "its back taken for its front (180 - h); its point tracks start there too, the motion is "
      "the true one",
      in_range(0.0, 1.0));
    v("clip_tracks", clip_tracks, false,
      "point tracks (model.tracks) follow the whole clip from its first frame and a window takes "
      "its rows of them (how far each spot has moved since the clip began), rather than starting "
      "at the window's first frame; needs model.tracks");
    v("real_root", real_root, "",
      "folder written by `skelmo import` (index.json and GLBs) whose characters' clips join the "
      "dataset beside the zoo; empty: none");
    v("real_count", real_count, 0,
      "windows drawn from the imported characters, species-balanced (a species, then one of its "
      "characters, a clip and a start, each uniformly); 0: every window of every clip",
      in_range(0, 100000000));
    v("real_test_species", real_test_species, Names{"fox", "tiger", "zebra", "camel", "seagull"},
      "imported species held out for the test split (unseen species)");
    v("real_val_species", real_val_species, Names{"wolf", "goat", "hawk"},
      "imported species held out for the val split");
    v("real_test_fraction", real_test_fraction, 0.1,
      "share of the other imported characters held out for test (paper Sec. 5.1: unseen "
      "characters of seen families); data.val_fraction more go to val",
      in_range(0.0, 0.5));
    v("real_proportions", real_proportions, 0.0,
      "spread of the proportion augmentation of imported training characters: each bone (a "
      "left/right pair alike) scaled by exp(u * spread), u uniform in [-1, 1], drawn anew per "
      "window; 0: the characters as imported (val and test windows always are)",
      in_range(0.0, 1.0));
    v("view_share", view_share, 0.0,
      "share of the samples `skelmo dataset build` renders from a random view (the motion turned "
      "by a heading drawn from the whole circle, the camera raised by up to "
      "data.view_max_elevation and framed by up to data.view_max_framing times the protocol's "
      "extent); the others get the protocol's front camera (0: all, as the benchmark)",
      in_range(0.0, 1.0));
    v("view_max_elevation", view_max_elevation, 30.0,
      "largest camera elevation of a random view, in degrees (drawn uniformly from 0)",
      in_range(0.0, 80.0));
    v("view_max_framing", view_max_framing, 4.0,
      "largest framing of a random view: the frame spans up to this many times the protocol's "
      "extent (4: the subject a quarter of the frame), drawn log-uniformly from 0.9",
      in_range(1.0, 8.0));
  }
};

struct VideoEncoderConfig {
  Backbone backbone;
  std::string weights;
  int64_t patch, layers;
  bool freeze;
  SKELMO_SECTION_DEFAULTS(VideoEncoderConfig)
  template <class V>
  void visit(V& v) {
    v("backbone", backbone, Backbone::conv,
      "image backbone: conv (patch encoder trained jointly) or dinov2 (ViT-S/14, converted "
      "weights)");
    v("weights", weights, "", "backbone weights file (dinov2: from scripts/convert_dinov2.py)");
    v("patch", patch, 8, "patch side in pixels (dinov2 needs 14)", in_range(1, 64));
    v("layers", layers, 2, "spatial + temporal self-attention layer pairs (paper Sec. 4.3)",
      in_range(0, 32));
    v("freeze", freeze, true, "freeze the backbone when weights are loaded");
  }
};

struct FusionConfig {
  FusionMode mode;
  SKELMO_SECTION_DEFAULTS(FusionConfig)
  template <class V>
  void visit(V& v) {
    v("mode", mode, FusionMode::bidirectional,
      "video-skeleton fusion per block (paper Sec. 4.3): bidirectional, one_way (S <- X), none "
      "(pooled video feature added)");
  }
};

struct InjectionConfig {
  bool enabled, mask;
  int64_t heads;
  SKELMO_SECTION_DEFAULTS(InjectionConfig)
  template <class V>
  void visit(V& v) {
    v("enabled", enabled, true, "texture-semantic injection (paper Sec. 4.2)");
    v("mask", mask, true, "joint j attends to joint k only when they share skinned vertices");
    v("heads", heads, 4, "cross-attention heads", in_range(1, 64));
  }
};

struct ModelConfig {
  int64_t dim, blocks, heads, hop_cap, temporal_window;
  double mlp_ratio, dropout;
  TopologyBias topology_bias;
  Representation representation;
  bool tracks, heading;
  VideoEncoderConfig video;
  FusionConfig fusion;
  InjectionConfig injection;
  SKELMO_SECTION_DEFAULTS(ModelConfig)
  template <class V>
  void visit(V& v) {
    v("dim", dim, 256, "hidden width C of joint and video tokens", in_range(8, 4096));
    v("blocks", blocks, 4, "denoiser blocks M", in_range(1, 64));
    v("heads", heads, 4, "attention heads", in_range(1, 64));
    v("mlp_ratio", mlp_ratio, 4.0, "MLP hidden width as a multiple of dim", in_range(0.5, 16.0));
    v("dropout", dropout, 0.1, "dropout in attention outputs and MLPs", in_range(0.0, 0.9));
    v("hop_cap", hop_cap, 5, "tree hop distances above this share one embedding", in_range(1, 64));
    v("temporal_window", temporal_window, 31,
      "frames each frame attends to in temporal attention (odd; the rest token is always seen)",
      in_range(1, 1023));
    v("topology_bias", topology_bias, TopologyBias::embedding,
      "skeletal attention topology term: embedding (AnyTop q/k embeddings) or scalar (per head)");
    v("representation", representation, Representation::global,
      "the motion the model works in: global xyz (paper), relative: parent-relative offsets "
      "(ablation, Sec. 5.3), rest_offset: global xyz minus the rest pose (zero = the rest pose "
      "held), or search_offset: global xyz minus the rest pose moved per frame by the root "
      "searched against the video (zero = the search's motion; the rest pose where the video "
      "has no plain backdrop to search against)");
    v("tracks", tracks, false,
      "each joint also follows the spot under its framed rest place through the driving video "
      "(Lucas-Kanade optical flow): the displacement joins its frame tokens and moves its "
      "joint<->patch locality prior with it; false = the paper's model");
    v("heading", heading, false,
      "each frame also gets the rest pose turned about the vertical axis by the heading fitted to "
      "its point tracks (least squares over the held tracks, whatever the character is), which "
      "joins its frame tokens; needs model.tracks");
    v.section("video", video, "video encoder (paper Sec. 4.3)");
    v.section("fusion", fusion, "bidirectional video-skeleton fusion (paper Sec. 4.3)");
    v.section("injection", injection, "skinning-aware texture-semantic injection (paper Sec. 4.2)");
  }
};

struct DiffusionConfig {
  int64_t steps;
  Schedule schedule;
  double beta_start, beta_end, cond_dropout, patch_dropout;
  Prediction prediction;
  Objective objective;
  SKELMO_SECTION_DEFAULTS(DiffusionConfig)
  template <class V>
  void visit(V& v) {
    v("steps", steps, 1000, "diffusion steps T", in_range(1, 100000));
    v("schedule", schedule, Schedule::cosine, "noise schedule");
    v("beta_start", beta_start, 1e-4, "first beta of the linear schedule",
      in_open_closed(0.0, 1.0));
    v("beta_end", beta_end, 0.02, "last beta of the linear schedule", in_open_closed(0.0, 1.0));
    v("prediction", prediction, Prediction::eps, "network target: eps (paper Sec. 4.4), x0 or v");
    v("objective", objective, Objective::diffusion,
      "diffusion, or regression: one step from pure noise to x0, to check the video pathway fast");
    v("cond_dropout", cond_dropout, 0.0,
      "probability of dropping the video in training (for classifier-free guidance)",
      in_range(0.0, 1.0));
    v("patch_dropout", patch_dropout, 0.0,
      "probability that a training sample keeps only its point tracks of the video (its patches "
      "dropped), so that the model also learns to read motion from the tracks alone; needs "
      "model.tracks",
      in_range(0.0, 1.0));
  }
};

struct TrainConfig {
  int64_t steps, batch_size, warmup_steps, lr_decay_every, log_every, val_every, val_samples,
      val_steps, checkpoint_every, keep_checkpoints;
  double lr, weight_decay, beta1, beta2, lr_decay, grad_clip, ema_decay, dist_timeout;
  SKELMO_SECTION_DEFAULTS(TrainConfig)
  template <class V>
  void visit(V& v) {
    v("steps", steps, 80000, "optimizer steps (paper: 80k)", in_range(1, 100000000));
    v("batch_size", batch_size, 16, "samples per step over all processes (paper: 16)",
      in_range(1, 65536));
    v("lr", lr, 1e-4, "AdamW learning rate (paper: 1e-4)", in_open_closed(0.0, 1.0));
    v("weight_decay", weight_decay, 0.01, "AdamW weight decay", in_range(0.0, 1.0));
    v("beta1", beta1, 0.9, "AdamW beta1", in_closed_open(0.0, 1.0));
    v("beta2", beta2, 0.999, "AdamW beta2", in_closed_open(0.0, 1.0));
    v("warmup_steps", warmup_steps, 0, "linear learning-rate warmup", at_least(0));
    v("lr_decay", lr_decay, 0.99, "learning-rate factor applied every lr_decay_every steps",
      in_open_closed(0.0, 1.0));
    v("lr_decay_every", lr_decay_every, 10000, "steps between learning-rate decays (paper: 10k)",
      at_least(1));
    v("grad_clip", grad_clip, 1.0, "gradient norm clip; 0 = off", at_least(0.0));
    v("ema_decay", ema_decay, 0.999, "EMA of the weights; 0 = off", in_closed_open(0.0, 1.0));
    v("log_every", log_every, 50, "steps between metrics.jsonl lines", at_least(1));
    v("val_every", val_every, 1000, "steps between validations", at_least(1));
    v("val_samples", val_samples, 32, "fixed validation subset size", in_range(1, 100000));
    v("val_steps", val_steps, 10, "DDIM steps for validation samples", in_range(1, 100000));
    v("checkpoint_every", checkpoint_every, 1000, "steps between checkpoints", at_least(1));
    v("keep_checkpoints", keep_checkpoints, 3, "latest checkpoints kept besides the best",
      in_range(1, 1000));
    v("dist_timeout", dist_timeout, 60.0,
      "seconds a training process waits for its peers (joining, each all-reduce) before it fails",
      in_range(1.0, 86400.0));
  }
};

struct EvalConfig {
  EvalSource source;
  std::string real_root;
  Split split;
  int64_t limit, samples, steps, chamfer_points;
  SKELMO_SECTION_DEFAULTS(EvalConfig)
  template <class V>
  void visit(V& v) {
    v("source", source, EvalSource::zoo,
      "zoo: cases from the zoo plan; real: windows of the imported characters of data.real_root "
      "(every window, or data.real_count species-balanced draws)");
    v("real_root", real_root, "datasets/0ad",
      "the imported characters (`skelmo import`) that eval.source=real evaluates; their split "
      "follows data.real_*");
    v("split", split, Split::test, "dataset split to evaluate");
    v("limit", limit, 100, "test cases, a fixed seeded list (paper Sec. 5.1: 100)",
      in_range(1, 1000000));
    v("samples", samples, 1, "samples per case; best-of-k and mean are both reported",
      in_range(1, 1000));
    v("steps", steps, 50, "DDIM steps per sample", in_range(1, 100000));
    v("chamfer_points", chamfer_points, 2048, "surface points per mesh for Chamfer distance",
      in_range(16, 1000000));
  }
};

struct SampleConfig {
  Sampler sampler;
  int64_t steps, samples, ik_iterations, max_video_frames;
  double eta, guidance, window_overlap, rigid_advantage, ik_tolerance, frame_margin;
  bool tracks_alone, searched_tracks, choose_by_silhouette, frame_subject, ik;
  StartHeading start_heading;
  SKELMO_SECTION_DEFAULTS(SampleConfig)
  template <class V>
  void visit(V& v) {
    v("sampler", sampler, Sampler::ddim, "ancestral ddpm or ddim");
    v("steps", steps, 50, "denoising steps (respaced from diffusion.steps)", in_range(1, 100000));
    v("eta", eta, 0.0, "DDIM stochasticity; 0 = deterministic", in_range(0.0, 1.0));
    v("guidance", guidance, 1.0, "classifier-free guidance scale on the video; 1 = off",
      in_range(0.0, 100.0));
    v("samples", samples, 1,
      "motions sampled per video (different noise); the first is the main output", in_range(1, 64));
    v("window_overlap", window_overlap, 0.5,
      "share of the window (data.frames) that consecutive windows of a longer video overlap "
      "and cross-fade over",
      in_range(0.0, 0.9));
    v("tracks_alone", tracks_alone, false,
      "read only the point tracks of the driving video, its patches dropped as "
      "diffusion.patch_dropout does in training");
    v("searched_tracks", searched_tracks, false,
      "the clip tracks (data.clip_tracks) are the joints of the asset's root searched per frame "
      "against the video's silhouette (over headings and depths), projected, not spots followed "
      "by optical flow; videos without a plain backdrop are tracked by flow");
    v("choose_by_silhouette", choose_by_silhouette, true,
      "output, for each sampled motion, the candidate that explains the video's silhouette "
      "best (sample/animate.h): the model's motion, the same with its root turned and moved "
      "per frame to the silhouette at a cost, or the rest pose turned and moved where it "
      "explains it clearly better; videos without a plain backdrop keep the model's");
    v("rigid_advantage", rigid_advantage, 0.35,
      "choose_by_silhouette takes the rest pose turned and moved only where its video cost is "
      "below this share of the better articulated candidate's (0: never; 1: whenever lower); "
      "calibrated on the val cases (experiments/root-search, experiments/framing)",
      in_range(0.0, 1.0));
    v("frame_subject", frame_subject, false,
      "find the subject in the driving video (the foreground over its backdrop) and cut every "
      "frame to the square that frames it as the protocol frames the asset; off, or no subject "
      "found: the centred square. Off by default: its scale is off by up to 2x for a subject far "
      "from its rest pose (experiments/framing)");
    v("frame_margin", frame_margin, 1.0,
      "with frame_subject, the cut shows this many times the protocol's extent about the subject "
      "(as eval --framing), and the root search's camera frames as widely: above 1, a cut whose "
      "scale is off stays inside the framings a model trained on views saw "
      "(data.view_max_framing)",
      in_range(0.5, 4.0));
    v("start_heading", start_heading, StartHeading::front,
      "which way the model takes the body to face in the video's first frame (where its point "
      "tracks start and its heading cue is measured from): front (facing the camera, as the "
      "protocol's videos), or search (the rest pose's root search's heading in frame 0, against "
      "the silhouette; the front where the video has no plain backdrop), whose motion then "
      "competes with the front's by its cost against the video");
    v("ik", ik, true, "fit rotations to the generated joints (paper Sec. 5.1)");
    v("ik_iterations", ik_iterations, 150, "IK iterations (paper: 150)", in_range(1, 100000));
    v("max_video_frames", max_video_frames, 2400,
      "a driving video longer than this after resampling to data.fps (2,400: 100 s at 24 fps) is "
      "refused unless --max-frames takes its first frames",
      in_range(1, 1000000));
    v("ik_tolerance", ik_tolerance, 1e-5, "IK stops when the mean joint error falls below this",
      at_least(0.0));
  }
};

struct Config {
  RunConfig run;
  DataConfig data;
  ModelConfig model;
  DiffusionConfig diffusion;
  TrainConfig train;
  EvalConfig eval;
  SampleConfig sample;
  template <class V>
  void visit(V& v) {
    v.section("run", run, "where and how a program runs");
    v.section("data", data, "datasets, videos and renders");
    v.section("model", model, "the denoiser (paper Sec. 4)");
    v.section("diffusion", diffusion, "noise schedule and training target (paper Sec. 4.4)");
    v.section("train", train, "optimization (paper Sec. 5.1)");
    v.section("eval", eval, "benchmark protocol (paper Sec. 5.1)");
    v.section("sample", sample, "sampling and IK post-processing");
  }
};

#undef SKELMO_SECTION_DEFAULTS

// A cross-field rule that does not hold: `key` is the field the message is about.
struct ConfigProblem {
  std::string key, message;
};

// Cross-field rules (single-field rules are checked while reading). Empty when the config is valid.
std::vector<ConfigProblem> validate(const Config& config);

// Every field as (dotted key, exact YAML text of its value), in declaration order.
std::vector<std::pair<std::string, std::string>> flatten(const Config& config);
bool operator==(const Config& a, const Config& b);
inline bool operator!=(const Config& a, const Config& b) {
  return !(a == b);
}

}  // namespace skelmo
