find_package(GTest REQUIRED)
option(EDGESCENE_TSAN "Instrument edgescene_net, edgescene_viewer, test_net and test_viewer with ThreadSanitizer (scripts/test-tsan)" OFF)
include(GoogleTest)

# Only test_data.cpp knows the source and build trees: every other test file compiles the same in any
# checkout, so ccache shares them.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/test_data.cpp PROPERTIES COMPILE_DEFINITIONS
                            "EDGESCENE_SOURCE_DIR=\"${CMAKE_SOURCE_DIR}\";EDGESCENE_BINARY_DIR=\"${CMAKE_BINARY_DIR}\"")

# One test binary per layer keeps link time low on two cores.
function(edgescene_test name dir)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  add_executable(${name} ${srcs} ${CMAKE_CURRENT_SOURCE_DIR}/test_data.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cli_process.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

edgescene_test(test_core core edgescene_core)
edgescene_test(test_backend backend edgescene_backend edgescene_core)
# test_sensor reads real images/video (opencv-doc samples) and the converter's golden tensors.
edgescene_test(test_sensor sensor edgescene_sensor edgescene_sim edgescene_eval edgescene_core opencv_core
               opencv_imgcodecs opencv_videoio nlohmann_json::nlohmann_json)
edgescene_test(test_sim sim edgescene_sim edgescene_sensor edgescene_backend edgescene_eval edgescene_core)
edgescene_test(test_eval eval edgescene_eval edgescene_core)
# bench: the benchmark-only code (traversal floor, hash-table bench, OctoMap / PCL baselines, the bench runs).
edgescene_test(test_bench bench edgescene_bench edgescene_core nlohmann_json::nlohmann_json)
edgescene_test(test_apps apps edgescene_eval edgescene_core nlohmann_json::nlohmann_json)
add_dependencies(test_apps edgescene)
edgescene_test(test_net net edgescene_net edgescene_sim edgescene_backend edgescene_core)
if(NOT EDGESCENE_TSAN)  # the ThreadSanitizer build runs the normal build's CLI (EDGESCENE_CLI, scripts/test-tsan)
  add_dependencies(test_net edgescene)
endif()
find_package(PNG REQUIRED)  # the screenshot test decodes the PNG
edgescene_test(test_viewer viewer edgescene_viewer edgescene_backend edgescene_core nlohmann_json::nlohmann_json PNG::PNG)
if(NOT EDGESCENE_TSAN)
  add_dependencies(test_viewer edgescene)
endif()
find_package(FlatBuffers REQUIRED)  # the codec tests build malformed-but-verifiable buffers
target_include_directories(test_net PRIVATE ${CMAKE_BINARY_DIR}/generated/net)
target_link_libraries(test_net PRIVATE flatbuffers::flatbuffers)
# io: MCAP / ROS 2 CDR output, checked with the npm reference readers (scripts/fetch_test_js) and the CLI; the frame sources (live streams served on loopback by ffmpeg)
# and the distributed playback of the demo videos (4 sensor processes + backend), poses3d JSON lines.
edgescene_test(test_io io edgescene_io edgescene_core nlohmann_json::nlohmann_json)
add_dependencies(test_io edgescene)

# scripts/test-tsan: ThreadSanitizer on the layers that start threads (net, viewer) and on their two test
# binaries. The algorithm layers they link start no threads and compile exactly as in build/ (ccache hits),
# which keeps this second build small on two cores; races inside them are out of its reach.
if(EDGESCENE_TSAN)
  foreach(t edgescene_net edgescene_viewer test_net test_viewer)
    target_compile_options(${t} PRIVATE -fsanitize=thread -g -O1)
    target_link_options(${t} PRIVATE -fsanitize=thread)
  endforeach()
endif()
