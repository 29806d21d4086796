cmake_minimum_required(VERSION 3.25)
project(safesac VERSION 0.1.0 LANGUAGES CXX)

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
option(SAFESAC_PYTHON "Build the Python extension module safesac._core (pip install . sets it)" OFF)
# Position-independent code always, so that the layers' static libraries can go into the Python
# module as they are: `make python` builds the module in the same build directory as the command line
# and the tests instead of compiling every layer a second time. Without semantic interposition GCC
# inlines as in a non-PIC build, so the command line and the module compute the same numbers
# (python/tests/test_runs.py compares their agent.bin byte for byte).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options(-fno-semantic-interposition)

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
# An imported target rather than the path, so that the installed package can find it again where it is
# used (cmake/safesacConfig.cmake.in).
add_library(safesac::osmesa UNKNOWN IMPORTED)
set_target_properties(safesac::osmesa PROPERTIES IMPORTED_LOCATION ${OSMESA_LIBRARY})

# The layers of src/ (src/LAYERS), bottom up: each folder is one library, safesac_<folder>, built from
# its .cpp files and linking the layers of the earlier lines. scripts/check-layers runs before any of
# them compiles, so that the build refuses an include of a later layer (or of a folder beside it).
file(STRINGS ${CMAKE_SOURCE_DIR}/src/LAYERS SAFESAC_LAYER_LINES REGEX "^[a-z]")
set(SAFESAC_LAYERS "")
set(_below "")
foreach(_line ${SAFESAC_LAYER_LINES})
  string(REGEX MATCHALL "[a-z_]+" _folders "${_line}")
  foreach(_layer ${_folders})
    if(_layer STREQUAL "python")
      continue()  # the extension module, below
    endif()
    file(GLOB_RECURSE _sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${_layer}/*.cpp)
    list(FILTER _sources EXCLUDE REGEX ".*/src/cli/main\\.cpp$")
    add_library(safesac_${_layer} STATIC ${_sources})
    target_link_libraries(safesac_${_layer} PUBLIC ${_below})
    list(APPEND SAFESAC_LAYERS ${_layer})
  endforeach()
  foreach(_layer ${_folders})
    if(NOT _layer STREQUAL "python")
      list(APPEND _below safesac_${_layer})
    endif()
  endforeach()
endforeach()

# What each layer uses from outside. The source tree is known only to what is built inside it: the
# installed package (cmake/install.cmake) finds its headers and data under its own prefix.
target_include_directories(safesac_base PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/src>)
target_compile_definitions(safesac_base PUBLIC
  $<BUILD_INTERFACE:SAFESAC_SOURCE_DIR="${CMAKE_SOURCE_DIR}">
  EIGEN_NO_AUTOMATIC_RESIZING)
target_compile_features(safesac_base PUBLIC cxx_std_20)
target_link_libraries(safesac_base PUBLIC yaml-cpp fmt::fmt)
target_link_libraries(safesac_nn PUBLIC Eigen3::Eigen Threads::Threads)
# MuJoCo and OSMesa stay behind the libraries that step or render its worlds: no public header
# includes them, so a program using the installed package links them but never compiles against them.
target_link_libraries(safesac_envs PRIVATE mujoco::mujoco safesac::osmesa)
target_link_libraries(safesac_run PRIVATE mujoco::mujoco)
target_link_libraries(safesac_run PUBLIC nlohmann_json::nlohmann_json)
target_link_libraries(safesac_cli PUBLIC CLI11::CLI11)

# Every layer but the command line: the library a C++ user links.
add_library(safesac_library INTERFACE)
target_link_libraries(safesac_library INTERFACE safesac_exp safesac_bench)
add_library(safesac::safesac ALIAS safesac_library)

find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_custom_target(check_layers
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/check-layers --quiet ${CMAKE_SOURCE_DIR}
    COMMENT "Checking that includes follow src/LAYERS" VERBATIM)
  add_dependencies(safesac_base check_layers)
else()
  message(WARNING "python3 not found: the layer check (scripts/check-layers) does not run in this build")
endif()

if(SAFESAC_PYTHON)
  # safesac._core for the package in python/safesac (pyproject.toml builds and installs only this).
  find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB _python_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/python/*.cpp)
  pybind11_add_module(_core MODULE ${_python_sources})
  target_link_libraries(_core PRIVATE safesac_run mujoco::mujoco)
  install(TARGETS _core LIBRARY DESTINATION safesac COMPONENT python)
  install(DIRECTORY configs/ DESTINATION safesac/configs COMPONENT python)
endif()

add_executable(safesac src/cli/main.cpp)
target_link_libraries(safesac PRIVATE safesac_cli)
set_target_properties(safesac PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(SAFESAC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # One executable per test file; the folder gives the ctest label (unit, learning, long). A test links
  # the layers whose headers it (or a tests/ helper it includes) includes.
  foreach(label unit learning long)
    file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${label}/*.cpp)
    foreach(src ${TEST_SOURCES})
      get_filename_component(name ${src} NAME_WE)
      file(STRINGS ${src} _includes REGEX "^#include \"")
      foreach(_helper ${_includes})
        if(_helper MATCHES "\"([a-z_]+\\.hpp)\"" AND EXISTS ${CMAKE_SOURCE_DIR}/tests/${CMAKE_MATCH_1})
          file(STRINGS ${CMAKE_SOURCE_DIR}/tests/${CMAKE_MATCH_1} _more REGEX "^#include \"")
          list(APPEND _includes ${_more})
        endif()
      endforeach()
      set(_uses "")
      foreach(_layer ${SAFESAC_LAYERS})
        if("${_includes}" MATCHES "#include \"${_layer}/")
          list(APPEND _uses safesac_${_layer})
        endif()
      endforeach()
      add_executable(${name} ${src})
      target_link_libraries(${name} PRIVATE ${_uses} GTest::gtest GTest::gtest_main)
      target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
      target_compile_definitions(${name} PRIVATE SAFESAC_BINARY="$<TARGET_FILE:safesac>"
        SAFESAC_SOURCE_DIR="${CMAKE_SOURCE_DIR}" EIGEN_NO_AUTOMATIC_RESIZING)
      # Recordings of exact numbers (tests/data) come from a Release -march=native build; other
      # builds (portable, sanitizer, debug) round differently (no FMA contraction) and skip them.
      if(NOT SAFESAC_PORTABLE AND NOT SAFESAC_SANITIZE)
        target_compile_definitions(${name} PRIVATE $<$<CONFIG:Release>:SAFESAC_RECORDED_NUMERICS>)
      endif()
      add_dependencies(${name} safesac)
      gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60
        WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
      list(APPEND _tests_${label} ${name})
    endforeach()
    # `cmake --build . --target unit_tests` builds what `ctest -L unit` runs (the CLI included), in
    # parallel: naming the executables as separate --target arguments builds them one after another.
    add_custom_target(${label}_tests)
    add_dependencies(${label}_tests safesac ${_tests_${label}})
  endforeach()
endif()

if(SAFESAC_BUILD_BENCH)
  find_package(benchmark QUIET)
  file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
  if(benchmark_FOUND AND BENCH_SOURCES)
    add_executable(safesac_microbench ${BENCH_SOURCES})
    target_link_libraries(safesac_microbench PRIVATE safesac_library benchmark::benchmark benchmark::benchmark_main)
  endif()
endif()

include(cmake/install.cmake)
include(cmake/slurm_tests.cmake)
