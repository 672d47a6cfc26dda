# octgi: photon-mapping irradiance stores on one shared tracer (see README.md, DESIGN in ../shared).
cmake_minimum_required(VERSION 3.20)
project(octgi LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
# ISO mode: -ffp-contract=off, so the same expression rounds the same in every inlining
# context (photon paths traced by two instantiations stay bit-identical).
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
option(OCTGI_NATIVE "Tune for the build machine (-march=native)" ON)

set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-restrict)
if(OCTGI_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(Threads REQUIRED)
find_package(glm REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(embree 3 REQUIRED)
# OpenEXR through pkg-config: Debian's Imath CMake config references a Python module we do not need.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OPENEXR REQUIRED IMPORTED_TARGET OpenEXR)
find_package(PNG REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_path(NANOFLANN_INCLUDE nanoflann.hpp REQUIRED)
find_path(FLANN_INCLUDE flann/flann.hpp REQUIRED)
find_library(LZ4_LIB lz4 REQUIRED)

# Git commit stamped into every CSV row.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE OCTGI_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
execute_process(COMMAND git status --porcelain WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE OCTGI_DIRTY OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT OCTGI_COMMIT)
  set(OCTGI_COMMIT "unknown")
elseif(OCTGI_DIRTY)
  set(OCTGI_COMMIT "${OCTGI_COMMIT}-dirty")
endif()

# One library per layer, in data-flow order (DESIGN.md). The stores link the core and scene
# layers only: their object files never see Embree.
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS tracer/core/*.cpp tracer/scene/*.cpp)
add_library(octgi_core STATIC ${CORE_SOURCES})
target_include_directories(octgi_core PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(octgi_core PUBLIC OCTGI_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                            OCTGI_COMMIT="${OCTGI_COMMIT}")
target_link_libraries(octgi_core PUBLIC glm::glm tomlplusplus::tomlplusplus Threads::Threads)

file(GLOB ACCEL_SOURCES CONFIGURE_DEPENDS tracer/accel/*.cpp)
add_library(octgi_accel STATIC ${ACCEL_SOURCES})
target_link_libraries(octgi_accel PUBLIC octgi_core embree)

file(GLOB_RECURSE STORE_SOURCES CONFIGURE_DEPENDS stores/*.cpp)
add_library(octgi_stores STATIC ${STORE_SOURCES})
target_include_directories(octgi_stores PUBLIC ${NANOFLANN_INCLUDE} ${FLANN_INCLUDE})
target_link_libraries(octgi_stores PUBLIC octgi_core ${LZ4_LIB})

file(GLOB RENDER_SOURCES CONFIGURE_DEPENDS experiments/render/*.cpp)
add_library(octgi_render STATIC ${RENDER_SOURCES})
target_link_libraries(octgi_render PUBLIC octgi_accel octgi_stores PkgConfig::OPENEXR PNG::PNG)

file(GLOB EXPERIMENT_LIB_SOURCES CONFIGURE_DEPENDS experiments/lib/*.cpp)
add_library(octgi_experiments STATIC ${EXPERIMENT_LIB_SOURCES})
target_link_libraries(octgi_experiments PUBLIC octgi_render)

file(GLOB TOOL_SOURCES CONFIGURE_DEPENDS experiments/*.cpp)
foreach(src ${TOOL_SOURCES})
  get_filename_component(tool ${src} NAME_WE)
  add_executable(${tool} ${src})
  target_link_libraries(${tool} PRIVATE octgi_experiments)
endforeach()

file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE octgi_experiments benchmark::benchmark)
endforeach()

enable_testing()
include(GoogleTest)
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS tests/*.cpp)
add_executable(octgi_tests ${TEST_SOURCES})
target_include_directories(octgi_tests PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(octgi_tests PRIVATE OCTGI_BINARY_DIR="${CMAKE_BINARY_DIR}")
target_link_libraries(octgi_tests PRIVATE octgi_experiments GTest::gtest GTest::gtest_main)
add_dependencies(octgi_tests run_experiment bench_tracers)
gtest_discover_tests(octgi_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
