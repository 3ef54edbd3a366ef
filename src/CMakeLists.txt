# core: geometry, skeletons, taxonomy, types, fusion math, assignment. Eigen (+ yaml/json/toml for rig I/O).
edgescene_layer(edgescene_core core)
target_link_libraries(edgescene_core PUBLIC Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json yaml-cpp
                      tomlplusplus::tomlplusplus)

# backend: pose3d (association, triangulation, skeleton model, tracking, prediction, feedback) and map.
edgescene_layer(edgescene_backend backend)
target_link_libraries(edgescene_backend PUBLIC edgescene_core PRIVATE Ceres::ceres absl::flat_hash_map)
# The map's per-class loops (fast log/exp, clamps, `omp simd` reductions) vectorise only when FP compares
# may be if-converted; nothing in the map relies on FP exception traps. -fopenmp-simd: pragmas only, no runtime.
file(GLOB map_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/backend/map/*.cpp)
set_source_files_properties(${map_srcs} PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-fopenmp-simd")

# sensor: the on-sensor pipeline (inference engines, detectors, top-down pose, 2.5D keypoints,
# segmentation, semantic point cloud, feedback fusion, SensorNode). OpenCV stays out of its headers.
edgescene_layer(edgescene_sensor sensor)
target_link_libraries(edgescene_sensor PUBLIC edgescene_core)
# OpenCV (core, imgproc) stays inside sensor .cpp files: the thermal blob detector's connected components.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
target_include_directories(edgescene_sensor SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(edgescene_sensor PRIVATE ${OpenCV_LIBS})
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

# apps: the one CLI. Subcommands live in src/apps/cmd_*.cpp and register themselves in main.cpp.
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/apps/*.cpp)
add_executable(edgescene ${app_srcs})
target_include_directories(edgescene PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(edgescene PRIVATE edgescene_backend edgescene_sim edgescene_eval edgescene_core CLI11::CLI11
                      nlohmann_json::nlohmann_json Threads::Threads)
# OctoMap: only the `bench map` baseline uses it (apps/cmd_bench_map.cpp).
find_package(octomap REQUIRED)
target_include_directories(edgescene SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(edgescene PRIVATE ${OCTOMAP_LIBRARIES})
