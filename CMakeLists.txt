# silodem: DEM engine for a draining 2-D silo (Bhateja set-up) and its analysis stage.
# Owns the build; dependencies are Debian packages found with find_package, never vendored.
cmake_minimum_required(VERSION 3.20)
project(silodem VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

option(SILODEM_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(SILODEM_FUZZ "Build libFuzzer targets (clang only)" OFF)
if(SILODEM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(MPI COMPONENTS CXX)

# The engine library: every src/ and kernels/ file except the CLI entry point.
file(GLOB SILODEM_SRC CONFIGURE_DEPENDS src/*.cpp src/analysis/*.cpp kernels/*.cpp)
list(REMOVE_ITEM SILODEM_SRC ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
add_library(silodem_core STATIC ${SILODEM_SRC})
target_include_directories(silodem_core PUBLIC src kernels ${HDF5_INCLUDE_DIRS})
target_link_libraries(silodem_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus
  CLI11::CLI11 nlohmann_json::nlohmann_json ${HDF5_C_LIBRARIES})
target_compile_options(silodem_core PRIVATE -Wall -Wextra)
if(MPI_CXX_FOUND)
  target_link_libraries(silodem_core PUBLIC MPI::MPI_CXX)
  target_compile_definitions(silodem_core PUBLIC SILODEM_HAVE_MPI=1)
endif()
# ISA flags only on the kernel files that need them, so the binary runs on any x86-64.
set_source_files_properties(kernels/avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
set_source_files_properties(kernels/avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512vl;-mavx2;-mfma")

add_executable(silodem src/main.cpp)
target_link_libraries(silodem PRIVATE silodem_core)

enable_testing()
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB SILODEM_TESTS CONFIGURE_DEPENDS tests/test_*.cpp)
add_executable(silodem_tests ${SILODEM_TESTS})
target_link_libraries(silodem_tests PRIVATE silodem_core GTest::gtest_main)
target_compile_definitions(silodem_tests PRIVATE
  SILODEM_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}" SILODEM_BINARY="$<TARGET_FILE:silodem>")
add_dependencies(silodem_tests silodem)
gtest_discover_tests(silodem_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

find_package(benchmark REQUIRED)
file(GLOB SILODEM_BENCH CONFIGURE_DEPENDS bench/bench_*.cpp)
if(SILODEM_BENCH)
  add_executable(silodem_bench ${SILODEM_BENCH})
  target_link_libraries(silodem_bench PRIVATE silodem_core benchmark::benchmark)
  target_compile_definitions(silodem_bench PRIVATE SILODEM_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endif()

# Extra CMake pieces owned by other files (fuzzers, MPI tests) are included when present.
file(GLOB SILODEM_CMAKE_PARTS CONFIGURE_DEPENDS cmake/*.cmake)
foreach(part ${SILODEM_CMAKE_PARTS})
  include(${part})
endforeach()
