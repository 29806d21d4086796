cmake_minimum_required(VERSION 3.25)
project(safesac LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(SAFESAC_PORTABLE "Build without -march=native (portable binaries)" OFF)
option(SAFESAC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SAFESAC_BUILD_TESTS "Build the test suite" ON)
option(SAFESAC_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)

set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
if(NOT SAFESAC_PORTABLE)
  add_compile_options($<$<CONFIG:Release>:-march=native>)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-maybe-uninitialized)
if(SAFESAC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(mujoco REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
find_library(OSMESA_LIBRARY OSMesa REQUIRED)

# Every .cpp under src/ except the CLI entry point forms the library.
file(GLOB_RECURSE SAFESAC_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
list(FILTER SAFESAC_SOURCES EXCLUDE REGEX ".*/src/cli/main\\.cpp$")
add_library(safesac_core STATIC ${SAFESAC_SOURCES})
target_include_directories(safesac_core PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_compile_definitions(safesac_core PUBLIC
  SAFESAC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  EIGEN_NO_AUTOMATIC_RESIZING)
target_link_libraries(safesac_core PUBLIC
  Eigen3::Eigen mujoco::mujoco yaml-cpp nlohmann_json::nlohmann_json CLI11::CLI11 fmt::fmt
  Threads::Threads ${OSMESA_LIBRARY})

add_executable(safesac src/cli/main.cpp)
target_link_libraries(safesac PRIVATE safesac_core)
set_target_properties(safesac PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(SAFESAC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # One executable per test file; the folder gives the ctest label (unit, learning, long).
  foreach(label unit learning long)
    file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${label}/*.cpp)
    foreach(src ${TEST_SOURCES})
      get_filename_component(name ${src} NAME_WE)
      add_executable(${name} ${src})
      target_link_libraries(${name} PRIVATE safesac_core GTest::gtest GTest::gtest_main)
      target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
      target_compile_definitions(${name} PRIVATE SAFESAC_BINARY="$<TARGET_FILE:safesac>")
      add_dependencies(${name} safesac)
      gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60
        WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
    endforeach()
  endforeach()
endif()

if(SAFESAC_BUILD_BENCH)
  find_package(benchmark QUIET)
  file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
  if(benchmark_FOUND AND BENCH_SOURCES)
    add_executable(safesac_microbench ${BENCH_SOURCES})
    target_link_libraries(safesac_microbench PRIVATE safesac_core benchmark::benchmark benchmark::benchmark_main)
  endif()
endif()

include(cmake/slurm_tests.cmake)
