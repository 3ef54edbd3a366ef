# core: geometry, skeletons, taxonomy, types, fusion math, assignment. Eigen (+ yaml/json/toml/XML for rig I/O).
edgescene_layer(edgescene_core core)
# tinyxml2 (Debian libtinyxml2-dev): the Qualisys .qca.txt calibration (core/calibration_import_qualisys.cpp).
find_package(tinyxml2 REQUIRED)
target_link_libraries(edgescene_core PUBLIC Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json yaml-cpp
                      tomlplusplus::tomlplusplus tinyxml2::tinyxml2)

# backend: pose3d (association, triangulation, skeleton model, tracking, prediction, feedback) and map.
edgescene_layer(edgescene_backend backend)
find_package(ZLIB REQUIRED)  # the snapshot's CRC-32
target_link_libraries(edgescene_backend PUBLIC edgescene_core PRIVATE Ceres::ceres absl::flat_hash_map ZLIB::ZLIB)
# The map's per-class loops (fast log/exp, clamps, `omp simd` reductions) vectorise only when FP compares
# may be if-converted; nothing in the map relies on FP exception traps. -fopenmp-simd: pragmas only, no runtime.
file(GLOB map_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/backend/map/*.cpp)
set_source_files_properties(${map_srcs} PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-fopenmp-simd")

# sensor: the on-sensor pipeline (inference engines, detectors, top-down pose, 2.5D keypoints,
# segmentation, semantic point cloud, feedback fusion, SensorNode). OpenCV stays out of its headers.
edgescene_layer(edgescene_sensor sensor)
target_link_libraries(edgescene_sensor PUBLIC edgescene_core PRIVATE opencv_core opencv_imgproc opencv_dnn)
# ONNX Runtime from third_party/ (scripts/fetch_models) as an IMPORTED target; the OpenCV DNN backend
# is always there. ON by default and used when the files are present (reconfigure after fetch_models).
set(EDGESCENE_ORT_DIR ${CMAKE_SOURCE_DIR}/third_party/onnxruntime)
option(EDGESCENE_WITH_ONNXRUNTIME "Build the ONNX Runtime inference backend (third_party/onnxruntime)" ON)
if(EDGESCENE_WITH_ONNXRUNTIME AND EXISTS ${EDGESCENE_ORT_DIR}/lib/libonnxruntime.so.1
   AND EXISTS ${EDGESCENE_ORT_DIR}/include/onnxruntime_cxx_api.h)
  add_library(onnxruntime::onnxruntime SHARED IMPORTED GLOBAL)
  set_target_properties(onnxruntime::onnxruntime PROPERTIES
    IMPORTED_LOCATION ${EDGESCENE_ORT_DIR}/lib/libonnxruntime.so.1
    IMPORTED_SONAME libonnxruntime.so.1
    INTERFACE_INCLUDE_DIRECTORIES ${EDGESCENE_ORT_DIR}/include)
  # Linked executables get the library's directory in their build RPATH (CMake's default for imported
  # shared libraries), so the binary finds libonnxruntime.so.1 without LD_LIBRARY_PATH.
  target_link_libraries(edgescene_sensor PRIVATE onnxruntime::onnxruntime)
  target_compile_definitions(edgescene_sensor PRIVATE EDGESCENE_HAVE_ONNXRUNTIME=1)
  message(STATUS "edgescene: ONNX Runtime backend from ${EDGESCENE_ORT_DIR}")
else()
  message(STATUS "edgescene: building without ONNX Runtime (run scripts/fetch_models, then reconfigure)")
endif()
# nanoflann (header-only, Debian libnanoflann-dev): KD-trees of the semantic cloud chain.
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
target_include_directories(edgescene_sensor SYSTEM PRIVATE ${NANOFLANN_INCLUDE_DIR})
# The cloud chain's per-class loops use core's fast_exp/fast_log; let them vectorise (no FP traps used).
file(GLOB sensor_cloud_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/sensor/cloud/*.cpp)
set_source_files_properties(${sensor_cloud_srcs} PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")

# sim: synthetic scenes and the virtual sensor network with ground truth.
edgescene_layer(edgescene_sim sim)
# The closed-loop runner (sim/closed_loop) drives the real SensorNode and BackendNode and scores with eval metrics.
target_link_libraries(edgescene_sim PUBLIC edgescene_core edgescene_sensor edgescene_backend edgescene_eval PRIVATE yaml-cpp)
# The default scene file config/hall.yaml is embedded in the binary (sim/hall_scene.hpp default_hall_yaml()).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/config/hall.yaml)
file(READ ${CMAKE_SOURCE_DIR}/config/hall.yaml ES_HALL_YAML)
configure_file(${CMAKE_SOURCE_DIR}/src/sim/default_hall.cpp.in ${CMAKE_BINARY_DIR}/generated/default_hall.cpp @ONLY)
target_sources(edgescene_sim PRIVATE ${CMAKE_BINARY_DIR}/generated/default_hall.cpp)

# eval: metrics and dataset readers.
edgescene_layer(edgescene_eval eval)
target_link_libraries(edgescene_eval PUBLIC edgescene_core PRIVATE nlohmann_json::nlohmann_json)
# 16-bit depth PNGs of the RGB-D sequences (eval/datasets/rgbd_sequence.cpp).
find_package(PNG REQUIRED)
target_link_libraries(edgescene_eval PRIVATE PNG::PNG)

# bench: benchmark-only code (the `bench map` / `bench cloud` measurements, the traversal floor, the
# hash-table bench, the OctoMap and PCL baselines). Only apps links it, so only it links the baselines.
edgescene_layer(edgescene_bench bench)
target_link_libraries(edgescene_bench PUBLIC edgescene_backend edgescene_sensor edgescene_sim edgescene_eval edgescene_core
                      PRIVATE absl::flat_hash_map nlohmann_json::nlohmann_json)
# OctoMap: the `bench map` baseline (bench/octomap_baseline.cpp).
find_package(octomap REQUIRED)
target_include_directories(edgescene_bench SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(edgescene_bench PRIVATE ${OCTOMAP_LIBRARIES})
# tsl::robin_map (Debian robin-map-dev, header-only): one of the tables of the hash-table bench; skipped when absent.
find_package(tsl-robin-map QUIET)
if(tsl-robin-map_FOUND)
  target_link_libraries(edgescene_bench PRIVATE tsl::robin_map)
  set_property(SOURCE ${CMAKE_SOURCE_DIR}/src/bench/hash_table_bench.cpp APPEND PROPERTY COMPILE_DEFINITIONS EDGESCENE_HAVE_ROBIN_MAP)
endif()
# PCL: optional, only the `bench cloud` baseline (bench/pcl_baseline.cpp). EDGESCENE_WITH_PCL=1 scripts/setup installs it.
find_package(PCL 1.10 QUIET COMPONENTS common filters kdtree search)
if(PCL_FOUND)
  set_property(SOURCE ${CMAKE_SOURCE_DIR}/src/bench/pcl_baseline.cpp APPEND PROPERTY COMPILE_DEFINITIONS EDGESCENE_HAVE_PCL)
  target_include_directories(edgescene_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(edgescene_bench PRIVATE ${PCL_LIBRARIES})
  message(STATUS "PCL ${PCL_VERSION}: bench cloud compares against VoxelGrid + StatisticalOutlierRemoval")
else()
  message(STATUS "PCL not found: bench cloud runs without the PCL baseline")
endif()

# apps: the one CLI. Subcommands live in src/apps/cmd_*.cpp and register themselves in main.cpp.
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/apps/*.cpp)
add_executable(edgescene ${app_srcs})
target_include_directories(edgescene PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(edgescene PRIVATE edgescene_bench edgescene_runtime edgescene_io edgescene_net edgescene_viewer edgescene_backend edgescene_sensor edgescene_sim edgescene_eval edgescene_core CLI11::CLI11
                      nlohmann_json::nlohmann_json Threads::Threads)
# OpenCV image/video I/O and drawing: `edgescene sensor` (apps/cmd_sensor.cpp).
target_link_libraries(edgescene PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
# Only models_dir.cpp knows the source tree, so the other apps files compile the same in any checkout (ccache).
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/apps/models_dir.cpp PROPERTIES COMPILE_DEFINITIONS
                            "EDGESCENE_DEFAULT_MODELS=\"${CMAKE_SOURCE_DIR}/third_party/models\"")

# net: FlatBuffers schemas + codec (always verified), ZeroMQ transport (optional CURVE), recorder, and
# the network adapters of the backend and the sensors. Generated headers stay inside src/net/*.cpp.
find_package(FlatBuffers REQUIRED)
find_program(FLATC flatc REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZMQ REQUIRED IMPORTED_TARGET libzmq)
set(net_schema ${CMAKE_SOURCE_DIR}/src/net/schemas/messages.fbs)
set(net_gen_dir ${CMAKE_BINARY_DIR}/generated/net)
add_custom_command(OUTPUT ${net_gen_dir}/messages_generated.h
                   COMMAND ${FLATC} --cpp -o ${net_gen_dir} ${net_schema}
                   DEPENDS ${net_schema} COMMENT "flatc messages.fbs")
add_custom_target(edgescene_net_schemas DEPENDS ${net_gen_dir}/messages_generated.h)
edgescene_layer(edgescene_net net)
add_dependencies(edgescene_net edgescene_net_schemas)
target_include_directories(edgescene_net PRIVATE ${net_gen_dir})
target_link_libraries(edgescene_net PUBLIC edgescene_backend edgescene_core Threads::Threads
                      PRIVATE flatbuffers::flatbuffers PkgConfig::ZMQ ZLIB::ZLIB)

# viewer: the embedded HTTP + WebSocket server (websocketpp + asio, header-only) and the three.js page (web/).
edgescene_layer(edgescene_viewer viewer)
target_link_libraries(edgescene_viewer PUBLIC edgescene_backend edgescene_core Threads::Threads PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(edgescene_viewer PRIVATE ASIO_STANDALONE _WEBSOCKETPP_CPP11_STL_)
# websocketpp 0.8.2 (Debian 12) does not compile as C++20 (template-ids on constructors): its one TU is C++17.
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/viewer/viewer_server.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17"
                            COMPILE_DEFINITIONS "EDGESCENE_SOURCE_DIR=\"${CMAKE_SOURCE_DIR}\"")
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/viewer/foxglove_server.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")

# io: inputs and outputs in other tools' formats: the sensors' frame sources (image files, videos, RGB-D
# folders, organised clouds, live cameras and streams with reconnection), OpenSim TRC, overlay PNGs,
# poses3d JSON lines, MCAP with ROS 2 CDR messages (zstd compresses the chunks, zlib's crc32 is MCAP's
# CRC-32). OpenCV stays in the .cpp files.
edgescene_layer(edgescene_io io)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
target_link_libraries(edgescene_io PUBLIC edgescene_backend edgescene_core PRIVATE edgescene_eval PkgConfig::ZSTD ZLIB::ZLIB
                      opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio nlohmann_json::nlohmann_json)

# runtime: the running system as a library (live backend, networked sensor loop, loop metrics, demo
# world, offline runner, real-time scheduling), linked by apps and by its own test binary.
edgescene_layer(edgescene_runtime runtime)
target_link_libraries(edgescene_runtime PUBLIC edgescene_io edgescene_net edgescene_viewer edgescene_backend edgescene_sensor
                      edgescene_sim edgescene_eval edgescene_core Threads::Threads PRIVATE nlohmann_json::nlohmann_json)

