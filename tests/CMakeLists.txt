find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary per layer keeps link time low on two cores.
function(edgescene_test name dir)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  add_executable(${name} ${srcs} ${CMAKE_CURRENT_SOURCE_DIR}/test_data.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE EDGESCENE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             EDGESCENE_BINARY_DIR="${CMAKE_BINARY_DIR}")
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

edgescene_test(test_core core edgescene_core)
edgescene_test(test_backend backend edgescene_backend edgescene_core)
edgescene_test(test_sensor sensor edgescene_sensor edgescene_sim edgescene_eval edgescene_core)
edgescene_test(test_sim sim edgescene_sim edgescene_sensor edgescene_backend edgescene_eval edgescene_core)
edgescene_test(test_eval eval edgescene_eval edgescene_core)
edgescene_test(test_apps apps edgescene_eval edgescene_core nlohmann_json::nlohmann_json)
add_dependencies(test_apps edgescene)
