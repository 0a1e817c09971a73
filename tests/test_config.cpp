#include <catch2/catch.hpp>

#include "helpers.h"
#include "skelmo/core/config_io.h"
#include "skelmo/core/error.h"

using namespace skelmo;
using Catch::Matchers::Contains;
using skelmo::test::TempDir;

namespace {

// The message of the ConfigError that loading these layers throws ("" if none is thrown).
std::string load_error(const std::vector<std::string>& files,
                       const std::vector<std::string>& sets = {}) {
  try {
    load_config(files, sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("defaults satisfy every rule and enum names follow YAML", "[config]") {
  Config c;
  CHECK(validate(c).empty());
  CHECK(c.train.steps == 80000);
  CHECK(c.train.lr == 1e-4);
  CHECK(to_string(c.run.device) == "auto");
  CHECK(to_string(FusionMode::one_way) == "one_way");
  CHECK(enum_names(Schedule{}) == std::vector<std::string>{"cosine", "linear"});
}

TEST_CASE("an unknown key in an overlay names that overlay's file, line and the known keys",
          "[config]") {
  TempDir dir;
  const auto base = dir.write("base.yaml", "model:\n  dim: 128\n");
  const auto overlay = dir.write("overlay.yaml", "model:\n  injection:\n    enabeld: false\n");
  const std::string error = load_error({base, overlay});
  CHECK_THAT(error, Contains(overlay + ":3:5: model.injection.enabeld: unknown key"));
  CHECK_THAT(error, Contains("(known: enabled, mask, heads)"));
}

TEST_CASE("an unknown section lists the sections", "[config]") {
  TempDir dir;
  const auto file = dir.write("x.yaml", "trian:\n  steps: 3\n");
  CHECK_THAT(load_error({file}),
             Contains(file + ":1:1: trian: unknown key (known: run, data, model, diffusion, "
                             "train, eval, sample, extends)"));
}

TEST_CASE("a wrong type names the key and the expected type", "[config]") {
  TempDir dir;
  CHECK_THAT(load_error({dir.write("a.yaml", "train:\n  steps: many\n")}),
             Contains("a.yaml:2:10: train.steps: expected integer, got 'many'"));
  CHECK_THAT(load_error({dir.write("b.yaml", "train:\n  steps: 1.5\n")}),
             Contains("train.steps: expected integer, got '1.5'"));
  CHECK_THAT(load_error({dir.write("c.yaml", "model:\n  injection:\n    enabled: maybe\n")}),
             Contains("model.injection.enabled: expected true or false, got 'maybe'"));
  CHECK_THAT(load_error({dir.write("d.yaml", "train: 5\n")}),
             Contains("d.yaml:1:8: train: expected a mapping (known: steps, batch_size"));
  CHECK_THAT(load_error({dir.write("e.yaml", "run:\n  name: [a, b]\n")}),
             Contains("run.name: expected a string, got a list"));
  CHECK_THAT(load_error({dir.write("f.yaml", "train:\n  lr: .nan\n")}),
             Contains("train.lr: expected a finite number"));
  CHECK_THAT(load_error({dir.write("g.yaml", "- 1\n- 2\n")}),
             Contains("g.yaml:1:1: expected a mapping of sections"));
}

TEST_CASE("a bad enum name lists the allowed values", "[config]") {
  TempDir dir;
  const auto file = dir.write("x.yaml", "diffusion:\n  schedule: cosin\n");
  CHECK_THAT(
      load_error({file}),
      Contains(file +
               ":2:13: diffusion.schedule: 'cosin' is not allowed (allowed: cosine, linear)"));
  CHECK_THAT(load_error({}, {"run.device=gpu"}), Contains("(allowed: cpu, cuda, auto)"));
}

TEST_CASE("an out-of-range value names the rule", "[config]") {
  TempDir dir;
  const auto file = dir.write("x.yaml", "train:\n  lr: -1\n");
  CHECK_THAT(load_error({file}),
             Contains(file + ":2:7: train.lr: -1 is out of range (must be in (0, 1])"));
  CHECK_THAT(
      load_error({}, {"train.steps=0"}),
      Contains("--set train.steps=0: train.steps: 0 is out of range (must be in [1, 1e+08])"));
  CHECK_THAT(load_error({}, {"run.threads=-2"}), Contains("must be >= 0"));
}

TEST_CASE("a --set error names the --set text", "[config]") {
  CHECK_THAT(load_error({}, {"train.lrr=1"}),
             Contains("--set train.lrr=1: train.lrr: unknown key (known: steps, batch_size, lr,"));
  CHECK_THAT(load_error({}, {"train.lr"}), Contains("--set train.lr: expected section.key=value"));
  CHECK_THAT(load_error({}, {"train..lr=1"}), Contains("empty key part"));
  CHECK_THAT(load_error({}, {"train.lr=[1"}), Contains("--set train.lr=[1:"));
}

TEST_CASE("YAML syntax errors and missing files name the file", "[config]") {
  TempDir dir;
  const auto file = dir.write("bad.yaml", "train:\n  lr: [1, 2\n");
  CHECK_THAT(load_error({file}), Contains(file + ":"));
  CHECK_THAT(load_error({file}), Contains("YAML syntax error"));
  CHECK_THAT(load_error({dir.path("missing.yaml")}), Contains("cannot read config file"));
  CHECK_THAT(load_error({dir.path()}), Contains("cannot read config file"));
}

TEST_CASE("layers apply in order: defaults < files left to right < --set", "[config]") {
  TempDir dir;
  const auto a = dir.write("a.yaml", "train:\n  lr: 0.5\n  steps: 7\n");
  const auto b = dir.write("b.yaml", "train:\n  lr: 0.25\n");
  auto r = load_config({a, b});
  CHECK(r.config.train.lr == 0.25);
  CHECK(r.config.train.steps == 7);  // b does not touch what only a set
  CHECK(r.config.train.batch_size == Config{}.train.batch_size);
  r = load_config({a, b}, {"train.lr=0.125", "model.injection.enabled=false"});
  CHECK(r.config.train.lr == 0.125);
  CHECK_FALSE(r.config.model.injection.enabled);
  CHECK(r.files == std::vector<std::string>{a, b});
  CHECK(r.overrides == std::vector<std::string>{"train.lr=0.125", "model.injection.enabled=false"});
  CHECK(load_config({b, a}).config.train.lr == 0.5);
}

TEST_CASE("extends loads the parent first, relative to the child, and rejects cycles", "[config]") {
  TempDir dir;
  const auto parent = dir.write("parent.yaml", "train:\n  lr: 0.5\n  steps: 9\n");
  const auto child = dir.write("sub/child.yaml", "extends: ../parent.yaml\ntrain:\n  lr: 0.25\n");
  const auto r = load_config({child});
  CHECK(r.config.train.lr == 0.25);
  CHECK(r.config.train.steps == 9);
  REQUIRE(r.files.size() == 2);
  CHECK(r.files[1] == child);

  const auto loop_a = dir.write("loop_a.yaml", "extends: loop_b.yaml\n");
  dir.write("loop_b.yaml", "extends: [loop_a.yaml]\n");
  CHECK_THAT(load_error({loop_a}), Contains("extends cycle"));
  const auto broken = dir.write("broken.yaml", "train:\n  lr: 0.1\nextends: nowhere.yaml\n");
  CHECK_THAT(load_error({broken}), Contains(broken + ":3:10: extends: cannot read config file"));
  CHECK_THAT(load_error({dir.write("odd.yaml", "extends: {a: 1}\n")}),
             Contains("extends: expected a file name"));
}

TEST_CASE("hostile configs: duplicate keys, special files, fan-out and depth are refused fast",
          "[config]") {
  TempDir dir;
  const auto dup = dir.write("dup.yaml", "train:\n  lr: 0.1\n  lr: 0.2\n");
  CHECK_THAT(load_error({dup}), Contains(dup + ":3:3: train.lr: duplicate key (first at line 2)"));
  CHECK_THAT(load_error({}, {"train={lr: 1, lr: 2}"}),
             Contains("--set train={lr: 1, lr: 2}:1:9: lr: duplicate key"));
  CHECK_THAT(load_error({dir.write("zero.yaml", "extends: /dev/zero\n")}),
             Contains("'/dev/zero': not a regular file"));
  CHECK_THAT(load_error({dir.path()}), Contains("not a regular file"));
  CHECK_THAT(load_error({dir.write("big.yaml", "# " + std::string(2 << 20, 'x') + "\n")}),
             Contains("is over 1 MiB"));
  // 31 files, each extending the next twice: 2^31 loads without memoising; each file once now.
  for (int i = 0; i < 31; ++i)
    dir.write("fan" + std::to_string(i) + ".yaml",
              i == 30 ? "train:\n  steps: 7\n"
                      : "extends: [fan" + std::to_string(i + 1) + ".yaml, fan" +
                            std::to_string(i + 1) + ".yaml]\n");
  const auto fan = load_config({dir.path("fan0.yaml")});
  CHECK(fan.config.train.steps == 7);
  CHECK(fan.files.size() == 31);
  // A chain longer than the file limit.
  for (int i = 0; i < 70; ++i)
    dir.write("chain" + std::to_string(i) + ".yaml",
              "extends: chain" + std::to_string(i + 1) + ".yaml\n");
  dir.write("chain70.yaml", "train:\n  steps: 7\n");
  CHECK_THAT(load_error({dir.path("chain0.yaml")}), Contains("extends reaches more than 64 files"));
  std::string deep = "train:\n  lr: ";
  for (int i = 0; i < 40; ++i) deep += "[";
  CHECK_THAT(load_error({dir.write("deep.yaml", deep + std::string(40, ']') + "\n")}),
             Contains("nested deeper than 32"));
}

TEST_CASE("cross-field rules name the key, where it was set and the rule", "[config]") {
  TempDir dir;
  const auto file = dir.write("x.yaml", "model:\n  dim: 100\n  heads: 3\n");
  CHECK_THAT(load_error({file}),
             Contains(file + ":2:8: model.dim: 100 must be divisible by model.heads (3)"));
  CHECK_THAT(load_error({}, {"model.temporal_window=30"}),
             Contains("--set model.temporal_window=30: model.temporal_window: 30 must be odd"));
  CHECK_THAT(load_error({}, {"sample.steps=2000"}),
             Contains("must not exceed diffusion.steps (1000)"));
  CHECK_THAT(load_error({}, {"model.video.backbone=dinov2"}), Contains("dinov2 needs patch 14"));
  CHECK_THAT(load_error({}, {"diffusion.patch_dropout=0.3"}),
             Contains("diffusion.patch_dropout: needs model.tracks"));
  CHECK(load_error({}, {"diffusion.patch_dropout=0.3", "model.tracks=true"}).empty());
  CHECK_THAT(
      load_error({}, {"sample.tracks_alone=true", "model.tracks=true"}),
      Contains("sample.tracks_alone: needs a model trained with diffusion.patch_dropout > 0"));
  CHECK_THAT(load_error({}, {"data.clip_tracks=true"}),
             Contains("data.clip_tracks: needs model.tracks"));
  CHECK_THAT(load_error({}, {"model.heading=true"}), Contains("model.heading: needs model.tracks"));
  CHECK(
      load_error({}, {"data.clip_tracks=true", "model.heading=true", "model.tracks=true"}).empty());
  Config c;
  c.diffusion.schedule = Schedule::linear;
  c.diffusion.beta_start = 0.5;
  REQUIRE(validate(c).size() == 1);
  CHECK(validate(c)[0].key == "diffusion.beta_start");
}

TEST_CASE("dump -> load gives the same config", "[config]") {
  Config c;
  c.run.name = "a: tricky # name \"quoted\"";
  c.run.dir = "123";  // a string that looks like a number
  c.run.device = Device::cpu;
  c.train.lr = 1.0 / 3.0;
  c.train.weight_decay = 1e-5;
  c.train.steps = 12345;
  c.diffusion.schedule = Schedule::linear;
  c.diffusion.beta_end = 0.0123456789012345;
  c.model.fusion.mode = FusionMode::one_way;
  c.model.injection.enabled = false;
  c.data.topology_augment = 0.0;
  REQUIRE(validate(c).empty());
  REQUIRE(c != Config{});

  const std::string text = dump_config(c, {"header line"});
  CHECK_THAT(text, Contains("# header line"));
  CHECK_THAT(text, Contains("weight_decay: 1.0e-05"));
  CHECK_THAT(text, Contains("# AdamW learning rate (paper: 1e-4); must be in (0, 1]"));
  CHECK_THAT(text, Contains("; one of cosine|linear\n  schedule: linear"));
  const Config back = parse_config(text, "dump");
  CHECK(back == c);
  CHECK(back.run.name == c.run.name);
  CHECK(dump_config(back) == dump_config(c));

  TempDir dir;
  CHECK(load_config({dir.write("dump.yaml", text)}).config == c);
}

TEST_CASE("the shipped configs load, and base.yaml is exactly the defaults", "[config]") {
  CHECK(load_config({"configs/base.yaml"}).config == Config{});
  // base.yaml lists every key, in order (regenerate it with `skelmo config > configs/base.yaml`).
  const auto keys_and_values = [](const std::string& yaml) {
    std::string lines;
    std::istringstream in(yaml);
    for (std::string line; std::getline(in, line);)
      if (!line.empty() && line.find_first_not_of(' ') != line.find('#')) lines += line + "\n";
    return lines;
  };
  CHECK(keys_and_values(skelmo::test::read_file("configs/base.yaml")) ==
        keys_and_values(dump_config(Config{})));
  for (const char* file :
       {"configs/ci.yaml", "configs/small.yaml", "configs/bundled.yaml", "configs/paper.yaml"}) {
    INFO(file);
    const auto r = load_config({file});
    CHECK(r.files.front() == "configs/base.yaml");
    CHECK(r.config != Config{});
  }
  const auto paper = load_config({"configs/paper.yaml"}).config;
  CHECK(paper.train.steps == 80000);
  CHECK(paper.train.batch_size == 16);
  CHECK(paper.train.lr == 1e-4);
  CHECK(paper.train.lr_decay == 0.99);
  CHECK(paper.train.lr_decay_every == 10000);
}

TEST_CASE("configs/bundled.yaml is small.yaml with the point-track recipe", "[config]") {
  Config expected = load_config({"configs/small.yaml"}).config;
  expected.data.clip_tracks = true;
  expected.model.tracks = expected.model.heading = true;
  expected.diffusion.patch_dropout = 0.5;
  expected.train.steps = 6000;
  expected.train.val_samples = 64;
  CHECK(load_config({"configs/bundled.yaml"}).config == expected);
}

TEST_CASE("older configs load: renamed keys and values, removed switches at their kept value",
          "[config]") {
  TempDir dir;
  const auto old = dir.write("old.yaml",
                             "data:\n  still_augment: 0.0\n  mirror_augment: 0\n"
                             "model:\n  representation: searched\n  silhouette: false\n"
                             "sample:\n  fit_tracks: false\n  search_candidate: false\n"
                             "  average: 1\n  fit_iterations: 0\n");
  const Config c = load_config({old}).config;
  CHECK(c.model.representation == Representation::search_offset);
  CHECK_FALSE(c.sample.choose_by_silhouette);
  CHECK(load_config({}, {"model.representation=offset"}).config.model.representation ==
        Representation::rest_offset);
  CHECK(load_config({}, {"sample.fit_tracks=true", "data.clip_tracks=true", "model.tracks=true"})
            .config.sample.searched_tracks);
  // A removed switch at another value cannot be honoured.
  CHECK_THAT(load_error({}, {"data.still_augment=0.2"}),
             Contains("--set data.still_augment=0.2: data.still_augment: removed (") &&
                 Contains("0.2 cannot be honoured: use SkelMo at commit ff04a3e"));
  CHECK_THAT(load_error({dir.write("s.yaml", "model:\n  silhouette: true\n")}),
             Contains("s.yaml:2:15: model.silhouette: removed"));
  CHECK_THAT(load_error({}, {"sample.average=4"}), Contains("sample.average: removed"));
  // The old and the new name together is a mistake.
  CHECK_THAT(load_error({dir.write("both.yaml",
                                   "sample:\n  fit_tracks: true\n"
                                   "  searched_tracks: true\n")}),
             Contains("sample.fit_tracks: the old name of sample.searched_tracks"));
  // Unknown keys are still unknown.
  CHECK_THAT(load_error({}, {"sample.fit_trackz=true"}), Contains("unknown key"));
}

TEST_CASE("every ablation overlay changes exactly its switch", "[config]") {
  const auto full = load_config({"configs/small.yaml"}).config;
  const auto differs = [&](const char* overlay) {
    const auto a = flatten(full), b = flatten(load_config({"configs/small.yaml", overlay}).config);
    std::vector<std::string> keys;
    for (size_t i = 0; i < a.size(); ++i)
      if (a[i] != b[i]) keys.push_back(a[i].first);
    return keys;
  };
  CHECK(differs("configs/ablations/no_inject.yaml") ==
        std::vector<std::string>{"model.injection.enabled"});
  CHECK(differs("configs/ablations/no_bidir.yaml") ==
        std::vector<std::string>{"model.fusion.mode"});
  CHECK(differs("configs/ablations/relative.yaml") ==
        std::vector<std::string>{"model.representation"});
}

TEST_CASE("describe_keys lists every key with type, default and rule", "[config]") {
  const std::string keys = describe_keys();
  CHECK_THAT(keys, Contains("train.lr = 0.0001  (number, must be in (0, 1])  AdamW learning rate"));
  CHECK_THAT(keys,
             Contains("model.fusion.mode = bidirectional  (one of bidirectional|one_way|none)"));
  CHECK(std::count(keys.begin(), keys.end(), '\n') == int(flatten(Config{}).size()));
}
