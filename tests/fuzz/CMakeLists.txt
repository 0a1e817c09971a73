# libFuzzer targets for the readers of files a user hands SkelMo (tests/fuzz/README.md).
# Configured by -DSKELMO_FUZZ=ON with clang (CMakePresets.json: preset `fuzz`, build-fuzz/); run
# by scripts/fuzz.sh. The readers are torch-free: the targets link a library of only the plain
# sources they reach, compiled with the fuzzer's coverage and ASan + UBSan, so this build needs
# no LibTorch compile and takes a few minutes.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SKELMO_FUZZ needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                      "configure with -DCMAKE_CXX_COMPILER=clang++ (cmake --preset fuzz)")
endif()

# The sources the readers reach: core, asset (glTF, BVH), the 0 A.D. formats and textures, and the dataset's
# records and shards, which draw on render/ for the samples' views.
set(SKELMO_FUZZ_LIBRARY_SOURCES
  ${SKELMO_CORE_SOURCES}
  ${SKELMO_ASSET_SOURCES}
  ${SKELMO_RENDER_SOURCES}
  ${SKELMO_ZOO_SOURCES}
  skelmo/zeroad/dds.cpp
  skelmo/zeroad/formats.cpp
  skelmo/data/dataset.cpp
  skelmo/data/sample.cpp
)
# build_info.cpp reads LibTorch's version header: nothing a reader needs.
list(REMOVE_ITEM SKELMO_FUZZ_LIBRARY_SOURCES skelmo/core/build_info.cpp)
list(TRANSFORM SKELMO_FUZZ_LIBRARY_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/)
set(SKELMO_FUZZ_SANITIZE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined)

add_library(skelmo_fuzz_lib STATIC ${SKELMO_FUZZ_LIBRARY_SOURCES})
skelmo_target_defaults(skelmo_fuzz_lib)
target_include_directories(skelmo_fuzz_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(skelmo_fuzz_lib PUBLIC ${SKELMO_FUZZ_SANITIZE}
                       PRIVATE -fsanitize=fuzzer-no-link)
target_link_options(skelmo_fuzz_lib PUBLIC ${SKELMO_FUZZ_SANITIZE})
target_link_libraries(skelmo_fuzz_lib
  PUBLIC spdlog::spdlog Eigen3::Eigen ${OpenCV_LIBS} nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp TinyGLTF::TinyGLTF ${SQUISH_LIBRARY} PkgConfig::LIBZIP ZLIB::ZLIB)

# One executable per reader; `skelmo_fuzz_seeds DIR` writes each one's seed corpus with the
# project's own writers.
set(SKELMO_FUZZ_TARGETS bvh config dataset_shard dds gltf pmd psa tensor_file)
foreach(name ${SKELMO_FUZZ_TARGETS})
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  skelmo_target_defaults(fuzz_${name})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE skelmo_fuzz_lib)
endforeach()
add_executable(skelmo_fuzz_seeds make_seeds.cpp)
skelmo_target_defaults(skelmo_fuzz_seeds)
target_link_libraries(skelmo_fuzz_seeds PRIVATE skelmo_fuzz_lib)
add_custom_target(fuzz DEPENDS skelmo_fuzz_seeds)
foreach(name ${SKELMO_FUZZ_TARGETS})
  add_dependencies(fuzz fuzz_${name})
endforeach()
