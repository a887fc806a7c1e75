cmake_minimum_required(VERSION 3.20)
project(grasplmi VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Grasp analysis as linear matrix inequality problems")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GRASPLMI_BUILD_TESTS "Build the tests" ON)
option(GRASPLMI_BUILD_BENCH "Build the benchmarks" ON)
option(GRASPLMI_BUILD_EXAMPLES "Build the example generators" ON)
option(GRASPLMI_BUILD_PYTHON "Build the Python module (pybind11)" ON)
set(GRASPLMI_PYTHON /usr/bin/python3 CACHE FILEPATH "Debian's Python 3 with NumPy: the Python module and the tests")
option(GRASPLMI_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GRASPLMI_FUZZ "Build the libFuzzer targets (clang; the library instrumented with ASan and UBSan)" OFF)

if(GRASPLMI_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(GRASPLMI_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GRASPLMI_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(simdjson 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(urdfdom REQUIRED)
find_package(console_bridge REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(Threads REQUIRED)

include(GNUInstallDirs)

add_library(grasplmi
  src/contact.cpp
  src/friction_cone.cpp
  src/grasp.cpp
  src/grasp_rank.cpp
  src/hand_model.cpp
  src/problem_io.cpp
  src/report.cpp
  src/analysis.cpp
  src/face_rank.cpp
  src/batch.cpp
  src/check.cpp
  src/trajectory.cpp
  src/solver/cones.cpp
  src/solver/cone_scaling.cpp
  src/solver/cones/nonnegative.cpp
  src/solver/cones/second_order.cpp
  src/solver/cones/semidefinite.cpp
  src/solver/cones/composite.cpp
  src/solver/kkt/kkt.cpp
  src/solver/kkt/dense.cpp
  src/solver/kkt/spans.cpp
  src/solver/kkt/grouped.cpp
  src/solver/kkt/grouped_elimination.cpp
  src/solver/kkt/grouping.cpp
  src/solver/kkt/block_elimination.cpp
  src/solver/kkt/schur.cpp
  src/solver/standard_form.cpp
  src/solver/model.cpp
  src/solver/methods/primal_dual.cpp
  src/solver/methods/barrier_newton.cpp
  src/solver/methods/barrier.cpp
  src/solver/equilibration.cpp
  src/solver/solver.cpp
  src/solver/sensitivity.cpp
)
add_library(grasplmi::grasplmi ALIAS grasplmi)
target_include_directories(grasplmi PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(grasplmi
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> simdjson::simdjson
          urdfdom::urdfdom_model console_bridge::console_bridge ${orocos_kdl_LIBRARIES})
target_include_directories(grasplmi PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_compile_features(grasplmi PUBLIC cxx_std_20)
# (-fno-math-errno: nothing reads errno, and without it every square root
# in the cones' kernels branches to a library call for negative arguments.)
target_compile_options(grasplmi PRIVATE -Wall -Wextra -Wpedantic -fno-math-errno)

add_executable(grasplmi_cli apps/grasplmi.cpp)
set_target_properties(grasplmi_cli PROPERTIES OUTPUT_NAME grasplmi)
target_link_libraries(grasplmi_cli PRIVATE grasplmi CLI11::CLI11)
target_compile_options(grasplmi_cli PRIVATE -Wall -Wextra)

# --- installation and the exported CMake package grasplmi::grasplmi --------
include(CMakePackageConfigHelpers)
install(TARGETS grasplmi grasplmi_cli EXPORT grasplmiTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/grasplmi DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT grasplmiTargets NAMESPACE grasplmi::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/grasplmi)
configure_package_config_file(cmake/grasplmiConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/grasplmiConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/grasplmi)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/grasplmiConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/grasplmiConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/grasplmiConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/grasplmi)

if(GRASPLMI_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(GRASPLMI_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(GRASPLMI_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()

if(GRASPLMI_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(bench_solver bench/bench_solver.cpp)
  target_link_libraries(bench_solver PRIVATE grasplmi benchmark::benchmark sdp dsdp glpk lapack blas m)
  target_compile_definitions(bench_solver PRIVATE GRASPLMI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # The whole call, repeated, for bench/instructions.sh (callgrind).
  add_executable(bench_instructions bench/instructions.cpp)
  target_link_libraries(bench_instructions PRIVATE grasplmi)
  target_include_directories(bench_instructions PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(bench_instructions PRIVATE GRASPLMI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

if(GRASPLMI_BUILD_EXAMPLES)
  # Writes examples/allegro_sphere_*.json from the Allegro URDF.
  add_executable(allegro_sphere tools/allegro_sphere.cpp)
  target_link_libraries(allegro_sphere PRIVATE grasplmi nlohmann_json::nlohmann_json)
endif()
