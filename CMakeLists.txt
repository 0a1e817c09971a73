cmake_minimum_required(VERSION 3.18)
project(skelmo VERSION 0.1.0 LANGUAGES CXX)

# Another LibTorch (e.g. a CUDA build) is picked up with -DCMAKE_PREFIX_PATH=/path/to/libtorch.
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "build type" FORCE)
endif()

find_package(Torch REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio video)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(TinyGLTF REQUIRED)
find_package(Catch2 2 REQUIRED)
find_package(pugixml REQUIRED)
find_package(ZLIB REQUIRED)
# libblas.so (Debian's alternatives route it to OpenBLAS, as LibTorch's): the attention's small
# products call cblas_sgemm directly (skelmo/model/batched_matmul.h).
set(BLA_VENDOR Generic)
find_package(BLAS REQUIRED)
find_package(assimp REQUIRED)  # Debian: libassimp-dev (FBX, COLLADA, ... import)
# Debian's libzip CMake package requires its command-line tools; pkg-config does not.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
# Debian's libsquish.pc names no prefix; the header and library are found directly.
find_path(SQUISH_INCLUDE_DIR squish.h REQUIRED)
find_library(SQUISH_LIBRARY squish REQUIRED)
find_program(SKELMO_CCACHE ccache)
# libFuzzer targets of the file readers (tests/fuzz/; clang, the preset `fuzz`). Off by default.
option(SKELMO_FUZZ "build the libFuzzer targets of tests/fuzz (needs clang)" OFF)

# Flags, compiler launcher and precompiled torch header, set per target.
function(skelmo_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  if(SKELMO_CCACHE)
    # ccache caches precompiled-header builds only with this sloppiness.
    set_target_properties(${target} PROPERTIES CXX_COMPILER_LAUNCHER
      "${CMAKE_COMMAND};-E;env;CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime;${SKELMO_CCACHE}")
  endif()
endfunction()

# One explicit list per area (folder). Sources that include <torch/torch.h> (~20 s each to compile)
# get the precompiled header; the others skip it so they stay fast. Keep torch out of headers
# that do not need it.
set(SKELMO_CORE_SOURCES
  skelmo/core/build_info.cpp
  skelmo/core/checksum.cpp
  skelmo/core/config.cpp
  skelmo/core/config_io.cpp
  skelmo/core/config_retired.cpp
  skelmo/core/files.cpp
  skelmo/core/image_size.cpp
  skelmo/core/limits.cpp
  skelmo/core/log.cpp
  skelmo/core/progress.cpp
  skelmo/core/run_dir.cpp
  skelmo/core/subprocess.cpp
  skelmo/core/tensor_file.cpp
)
set(SKELMO_ASSET_SOURCES
  skelmo/asset/animation_sampling.cpp
  skelmo/asset/asset_files.cpp
  skelmo/asset/assimp_animation.cpp
  skelmo/asset/assimp_import.cpp
  skelmo/asset/assimp_material.cpp
  skelmo/asset/assimp_mesh.cpp
  skelmo/asset/bvh.cpp
  skelmo/asset/gltf_accessor.cpp
  skelmo/asset/gltf_animation.cpp
  skelmo/asset/gltf_build.cpp
  skelmo/asset/gltf_clip.cpp
  skelmo/asset/gltf_export.cpp
  skelmo/asset/gltf_import.cpp
  skelmo/asset/gltf_mesh.cpp
  skelmo/asset/import.cpp
  skelmo/asset/joints_json.cpp
  skelmo/asset/motion.cpp
  skelmo/asset/normalize.cpp
  skelmo/asset/skeleton.cpp
  skelmo/asset/surface.cpp
  skelmo/asset/transform.cpp
)
set(SKELMO_RENDER_SOURCES
  skelmo/render/blender.cpp
  skelmo/render/camera.cpp
  skelmo/render/preview.cpp
  skelmo/render/rasterizer.cpp
  skelmo/render/skinned.cpp
  skelmo/render/video.cpp
  skelmo/render/views.cpp
)
# Real characters from the game 0 A.D.'s art archive: its formats, actors and the import.
set(SKELMO_ZEROAD_SOURCES
  skelmo/zeroad/actors.cpp
  skelmo/zeroad/archive.cpp
  skelmo/zeroad/dds.cpp
  skelmo/zeroad/formats.cpp
  skelmo/zeroad/library.cpp
  skelmo/zeroad/rig.cpp
  skelmo/zeroad/skeletons.cpp
)
# Fitting a character to a video without learning (classical vision and optimization): the
# foreground, point tracks, the root search, the per-case optimization. The foreground is torch-free.
set(SKELMO_FIT_PLAIN_SOURCES
  skelmo/fit/foreground.cpp
)
set(SKELMO_FIT_SOURCES
  skelmo/fit/optimize.cpp
  skelmo/fit/rig.cpp
  skelmo/fit/root_search.cpp
  skelmo/fit/targets.cpp
  skelmo/fit/tracks.cpp
  skelmo/fit/video_search.cpp
)
set(SKELMO_ZOO_SOURCES
  skelmo/zoo/actions.cpp
  skelmo/zoo/builder.cpp
  skelmo/zoo/character.cpp
  skelmo/zoo/families_legged.cpp
  skelmo/zoo/families_other.cpp
  skelmo/zoo/gait.cpp
  skelmo/zoo/motion.cpp
  skelmo/zoo/pose.cpp
  skelmo/zoo/texture.cpp
  skelmo/zoo/tube.cpp
)
set(SKELMO_IK_SOURCES
  skelmo/ik/ik.cpp
)
# Dataset records, shards and the builder are torch-free; batching and the loader use torch.
set(SKELMO_DATA_SOURCES
  skelmo/data/build.cpp
  skelmo/data/dataset.cpp
  skelmo/data/proportions.cpp
  skelmo/data/real_source.cpp
  skelmo/data/sample.cpp
  skelmo/data/stats.cpp
)
set(SKELMO_DATA_TORCH_SOURCES
  skelmo/data/batch.cpp
  skelmo/data/dataset_tracks.cpp
  skelmo/data/loader.cpp
)
# Metrics and baselines of the evaluator (torch-free).
set(SKELMO_EVAL_SOURCES
  skelmo/eval/aggregate.cpp
  skelmo/eval/metrics.cpp
  skelmo/eval/report.cpp
  skelmo/eval/rerig.cpp
)
# The benchmark protocol: the model's methods and the baselines (fit/ holds the optimization).
set(SKELMO_EVAL_TORCH_SOURCES
  skelmo/eval/cases.cpp
  skelmo/eval/evaluate.cpp
  skelmo/eval/truth_tracks.cpp
)
# The trainer: optimization, checkpoints, distributed data parallel.
set(SKELMO_TRAIN_SOURCES
  skelmo/train/checkpoint.cpp
  skelmo/train/distributed.cpp
  skelmo/train/draws.cpp
  skelmo/train/ema.cpp
  skelmo/train/run.cpp
  skelmo/train/source.cpp
  skelmo/train/trainer.cpp
  skelmo/train/validation.cpp
)
# The trainer's torch-free parts.
set(SKELMO_TRAIN_PLAIN_SOURCES
  skelmo/train/interrupt.cpp
  skelmo/train/metrics.cpp
  skelmo/train/schedule.cpp
)
# The sampler: driving-video input, windows, generation, IK and export, benchmark.
set(SKELMO_SAMPLE_SOURCES
  skelmo/sample/outputs.cpp
  skelmo/sample/subject_framing.cpp
  skelmo/sample/video_input.cpp
  skelmo/sample/windows.cpp
)
set(SKELMO_SAMPLE_TORCH_SOURCES
  skelmo/sample/animate.cpp
  skelmo/sample/benchmark.cpp
  skelmo/sample/generate.cpp
  skelmo/sample/pipeline.cpp
  skelmo/sample/settings.cpp
)
set(SKELMO_MODEL_SOURCES
  skelmo/model/attention.cpp
  skelmo/model/batched_matmul.cpp
  skelmo/model/benchmark.cpp
  skelmo/model/cost.cpp
  skelmo/model/denoiser.cpp
  skelmo/model/dinov2.cpp
  skelmo/model/injection.cpp
  skelmo/model/representation.cpp
  skelmo/model/safetensors.cpp
  skelmo/model/synthetic.cpp
  skelmo/model/topology.cpp
  skelmo/model/video.cpp
)
set(SKELMO_DIFFUSION_SOURCES
  skelmo/diffusion/gaussian.cpp
  skelmo/diffusion/sampler.cpp
)
set(SKELMO_TORCH_SOURCES
  skelmo/core/machine.cpp
  ${SKELMO_FIT_SOURCES}
  ${SKELMO_MODEL_SOURCES}
  ${SKELMO_DIFFUSION_SOURCES}
  ${SKELMO_DATA_TORCH_SOURCES}
  ${SKELMO_TRAIN_SOURCES}
  ${SKELMO_EVAL_TORCH_SOURCES}
  ${SKELMO_SAMPLE_TORCH_SOURCES}
)
set(SKELMO_PLAIN_SOURCES
  ${SKELMO_CORE_SOURCES}
  ${SKELMO_ASSET_SOURCES}
  ${SKELMO_RENDER_SOURCES}
  ${SKELMO_ZOO_SOURCES}
  ${SKELMO_ZEROAD_SOURCES}
  ${SKELMO_FIT_PLAIN_SOURCES}
  ${SKELMO_IK_SOURCES}
  ${SKELMO_DATA_SOURCES}
  ${SKELMO_EVAL_SOURCES}
  ${SKELMO_TRAIN_PLAIN_SOURCES}
  ${SKELMO_SAMPLE_SOURCES}
)
set_source_files_properties(${SKELMO_PLAIN_SOURCES} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)

add_library(skelmo STATIC ${SKELMO_TORCH_SOURCES} ${SKELMO_PLAIN_SOURCES})
skelmo_target_defaults(skelmo)
target_include_directories(skelmo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# TinyGLTF::TinyGLTF before assimp::assimp: see skelmo_tests below (libdraco's own tinygltf).
target_link_libraries(skelmo
  PUBLIC torch spdlog::spdlog Eigen3::Eigen ${OpenCV_LIBS}
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF assimp::assimp PkgConfig::LIBZIP pugixml::pugixml ZLIB::ZLIB
          ${SQUISH_LIBRARY} BLAS::BLAS)
target_precompile_headers(skelmo PRIVATE <torch/torch.h>)
set_source_files_properties(skelmo/core/build_info.cpp PROPERTIES COMPILE_DEFINITIONS
  "SKELMO_VERSION=\"${PROJECT_VERSION}\";SKELMO_SOURCE_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}\";SKELMO_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")

add_executable(skelmo_cli
  skelmo/cli/main.cpp
  skelmo/cli/common.cpp
  skelmo/cli/bench.cpp
  skelmo/cli/bench_data.cpp
  skelmo/cli/bench_render.cpp
  skelmo/cli/bench_sample.cpp
  skelmo/cli/config_cmd.cpp
  skelmo/cli/dataset.cpp
  skelmo/cli/eval.cpp
  skelmo/cli/export.cpp
  skelmo/cli/render.cpp
  skelmo/cli/import.cpp
  skelmo/cli/info.cpp
  skelmo/cli/sample.cpp
  skelmo/cli/train.cpp
  skelmo/cli/version.cpp
  skelmo/cli/zoo.cpp
)
skelmo_target_defaults(skelmo_cli)
set_target_properties(skelmo_cli PROPERTIES OUTPUT_NAME skelmo)
target_link_libraries(skelmo_cli PRIVATE skelmo CLI11::CLI11 nlohmann_json::nlohmann_json)

# Tests: one Catch2 binary, each TEST_CASE a CTest test. Files that include torch use the PCH.
set(SKELMO_TEST_TORCH_SOURCES
  tests/test_data.cpp
  tests/test_diffusion.cpp
  tests/test_fit.cpp
  tests/test_model.cpp
  tests/test_model_dinov2.cpp
  tests/test_sample.cpp
  tests/test_train.cpp
)
set(SKELMO_TEST_PLAIN_SOURCES
  tests/test_asset.cpp
  tests/test_asset_assimp.cpp
  tests/test_asset_build.cpp
  tests/test_bad_input.cpp
  tests/test_cli.cpp
  tests/test_config.cpp
  tests/test_core.cpp
  tests/test_eval.cpp
  tests/test_fuzz_regressions.cpp
  tests/test_ik.cpp
  tests/test_render.cpp
  tests/test_zeroad.cpp
  tests/test_zoo.cpp
)
set_source_files_properties(${SKELMO_TEST_PLAIN_SOURCES} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
add_executable(skelmo_tests ${SKELMO_TEST_TORCH_SOURCES} ${SKELMO_TEST_PLAIN_SOURCES})
skelmo_target_defaults(skelmo_tests)
# TinyGLTF before assimp here and in skelmo: Debian's libdraco, which libassimp needs, exports a
# tinygltf of its own, and the copy loaded first serves every tinygltf call (draco's corrupts
# SkelMo's models). The tests call Assimp's exporter to write fixtures.
target_link_libraries(skelmo_tests PRIVATE skelmo Catch2::Catch2WithMain nlohmann_json::nlohmann_json
                      PkgConfig::LIBZIP TinyGLTF::TinyGLTF assimp::assimp)
target_precompile_headers(skelmo_tests REUSE_FROM skelmo)
set_source_files_properties(tests/test_cli.cpp tests/test_bad_input.cpp tests/test_asset.cpp
  tests/test_asset_assimp.cpp tests/test_train.cpp tests/test_sample.cpp PROPERTIES COMPILE_DEFINITIONS
  "SKELMO_BINARY=\"$<TARGET_FILE:skelmo_cli>\"")
add_dependencies(skelmo_tests skelmo_cli)

include(CTest)
include(Catch)
# The layering and size rules of the README's "Layout" (scripts/check_layout.py).
add_test(NAME layout COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_layout.py)
catch_discover_tests(skelmo_tests WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})

if(SKELMO_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
