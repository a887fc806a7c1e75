find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(model_tests
  test_contact.cpp
  test_friction_cone.cpp
  test_grasp_map.cpp
  test_problem_io.cpp
)
target_link_libraries(model_tests PRIVATE grasplmi GTest::gtest_main simdjson::simdjson)
target_compile_definitions(model_tests PRIVATE GRASPLMI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(model_tests DISCOVERY_TIMEOUT 60)

add_executable(solver_tests test_solver.cpp)
target_link_libraries(solver_tests PRIVATE grasplmi GTest::gtest_main sdp lapack blas m)
gtest_discover_tests(solver_tests DISCOVERY_TIMEOUT 60)

add_executable(grasp_tests test_grasp_problems.cpp test_report.cpp test_gradient.cpp)
target_link_libraries(grasp_tests PRIVATE grasplmi GTest::gtest_main nlohmann_json::nlohmann_json sdp lapack blas m)
target_compile_definitions(grasp_tests PRIVATE GRASPLMI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(grasp_tests DISCOVERY_TIMEOUT 60)

add_executable(linearized_tests test_linearized.cpp)
target_link_libraries(linearized_tests PRIVATE grasplmi GTest::gtest_main glpk)
gtest_discover_tests(linearized_tests DISCOVERY_TIMEOUT 60)

add_executable(hand_tests test_hand_model.cpp)
target_link_libraries(hand_tests PRIVATE grasplmi GTest::gtest_main nlohmann_json::nlohmann_json urdfdom::urdfdom_model)
target_compile_definitions(hand_tests PRIVATE GRASPLMI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(hand_tests DISCOVERY_TIMEOUT 60)

add_test(NAME cli COMMAND ${GRASPLMI_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.py $<TARGET_FILE:grasplmi_cli>)
# (under the sanitizers a quarter of the corpus' answers: its memory checks,
# 10 minutes for the whole, need no more; the Release run checks every answer)
if(GRASPLMI_SANITIZE)
  set(GRASPLMI_INSTANCES_SHARE --share 4)
endif()
add_test(NAME instances COMMAND ${GRASPLMI_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_instances.py $<TARGET_FILE:grasplmi_cli>
         ${GRASPLMI_INSTANCES_SHARE})
set_tests_properties(cli PROPERTIES ENVIRONMENT "GRASPLMI_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

# Counting allocations wraps malloc, which the sanitizers' runtime owns.
if(NOT GRASPLMI_SANITIZE)
  add_executable(no_alloc_tests test_no_alloc.cpp)
  target_link_libraries(no_alloc_tests PRIVATE grasplmi GTest::gtest_main)
  target_compile_definitions(no_alloc_tests PRIVATE GRASPLMI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(no_alloc_tests PRIVATE -rdynamic)
  gtest_discover_tests(no_alloc_tests DISCOVERY_TIMEOUT 60)
endif()

# Install into a scratch prefix and build a tiny consumer with find_package.
if(NOT GRASPLMI_SANITIZE)
  add_test(NAME package_consumer COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
    -DEXAMPLES_DIR=${PROJECT_SOURCE_DIR}/examples
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
endif()

if(GRASPLMI_BUILD_PYTHON)
  add_test(NAME python COMMAND ${GRASPLMI_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python PROPERTIES ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;GRASPLMI_SOURCE_DIR=${PROJECT_SOURCE_DIR};GRASPLMI_CLI=$<TARGET_FILE:grasplmi_cli>;MPLBACKEND=Agg")
endif()
