# libFuzzer targets (EDGESCENE_BUILD_FUZZ=ON, clang only; scripts/fuzz configures build-fuzz/). The codec
# target compiles the codec's own sources with the sanitizers instead of linking edgescene_net, which
# would pull in ZeroMQ, the backend and Ceres: the fuzz build stays a handful of files.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "EDGESCENE_BUILD_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++): libFuzzer is clang's")
endif()
find_package(FlatBuffers REQUIRED)  # imported targets are per directory

# -O1 -UNDEBUG: fast enough, and Eigen's and the core types' asserts stay on. fuzzer-no-link: coverage
# instrumentation only, so that the corpus writer links the same objects without libFuzzer's main.
set(sanitizers -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g -O1 -UNDEBUG)
add_library(edgescene_codec_instrumented OBJECT
            ${CMAKE_SOURCE_DIR}/src/net/codec.cpp ${CMAKE_SOURCE_DIR}/src/net/codec_decode.cpp
            ${CMAKE_SOURCE_DIR}/src/net/quantised_joints.cpp ${CMAKE_SOURCE_DIR}/src/net/wire_id.cpp
            ${CMAKE_SOURCE_DIR}/src/net/decode_error.cpp)
add_dependencies(edgescene_codec_instrumented edgescene_net_schemas)
target_include_directories(edgescene_codec_instrumented PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/generated/net)
target_link_libraries(edgescene_codec_instrumented PUBLIC Eigen3::Eigen flatbuffers::flatbuffers)
target_compile_options(edgescene_codec_instrumented PUBLIC ${sanitizers} -fsanitize=fuzzer-no-link)

add_executable(codec_fuzz codec_fuzz.cpp)
target_link_libraries(codec_fuzz PRIVATE edgescene_codec_instrumented)
target_link_options(codec_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)

add_executable(write_codec_corpus write_codec_corpus.cpp)
target_link_libraries(write_codec_corpus PRIVATE edgescene_codec_instrumented)
target_link_options(write_codec_corpus PRIVATE -fsanitize=address,undefined)

# The file readers: core (the rig formats and their checks), the data-set and point-cloud readers and
# the map snapshot, instrumented likewise; their libraries (yaml-cpp, toml++, nlohmann-json, tinyxml2,
# zlib) are linked as they are.
find_package(tinyxml2 REQUIRED)
find_package(ZLIB REQUIRED)
file(GLOB core_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/core/*.cpp)
add_library(edgescene_file_readers_instrumented OBJECT
            ${core_srcs} ${CMAKE_SOURCE_DIR}/src/eval/datasets/trc_reader.cpp
            ${CMAKE_SOURCE_DIR}/src/eval/datasets/openpose_json.cpp ${CMAKE_SOURCE_DIR}/src/eval/datasets/shelf_gt.cpp
            ${CMAKE_SOURCE_DIR}/src/eval/datasets/token_reader.cpp ${CMAKE_SOURCE_DIR}/src/eval/metrics/shelf_joints.cpp
            ${CMAKE_SOURCE_DIR}/src/eval/datasets/pointcloud_io.cpp ${CMAKE_SOURCE_DIR}/src/backend/map/snapshot.cpp
            ${CMAKE_SOURCE_DIR}/src/backend/map/voxel_map.cpp ${CMAKE_SOURCE_DIR}/src/backend/map/class_fusion.cpp
            ${CMAKE_SOURCE_DIR}/src/eval/datasets/fourda_detections.cpp ${CMAKE_SOURCE_DIR}/src/eval/datasets/paf_grouping.cpp
            ${CMAKE_SOURCE_DIR}/src/eval/datasets/panoptic_skeleton.cpp)
target_include_directories(edgescene_file_readers_instrumented PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(edgescene_file_readers_instrumented PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json yaml-cpp
                      tomlplusplus::tomlplusplus tinyxml2::tinyxml2 ZLIB::ZLIB absl::flat_hash_map)
target_compile_options(edgescene_file_readers_instrumented PUBLIC ${sanitizers} -fsanitize=fuzzer-no-link)

add_executable(file_formats_fuzz file_formats_fuzz.cpp)
target_link_libraries(file_formats_fuzz PRIVATE edgescene_file_readers_instrumented)
target_link_options(file_formats_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
