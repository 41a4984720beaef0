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
option(BUILD_TESTING "Build the GoogleTest suite (tests/) and register the tests with ctest" ON)
option(SILODEM_BUILD_BENCHMARKS "Build the Google Benchmark suite (bench/)" ON)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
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
find_package(HDF5 REQUIRED COMPONENTS C HL)
find_package(MPI COMPONENTS CXX)

# One static library per layer, each linking only the layer below it (docs/HACKING.md has the graph;
# tests/layout checks that no include points to a later layer). Include roots: src/ and the project root.
set(SILODEM_LAYERS silodem_core silodem_engine silodem_kernels silodem_sim silodem_run silodem_analysis
  silodem_ensemble silodem_cli)
function(silodem_layer name below)
  cmake_parse_arguments(L "" "" "SOURCES" ${ARGN})
  add_library(${name} STATIC ${L_SOURCES})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/silodem>)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  if(below)
    target_link_libraries(${name} PUBLIC ${below})
  endif()
endfunction()
file(GLOB SILODEM_CORE_SRC CONFIGURE_DEPENDS src/core/*.cpp)
file(GLOB SILODEM_ENGINE_SRC CONFIGURE_DEPENDS src/engine/*.cpp)
file(GLOB SILODEM_KERNELS_SRC CONFIGURE_DEPENDS kernels/*.cpp)
file(GLOB SILODEM_SIM_SRC CONFIGURE_DEPENDS src/sim/*.cpp)
file(GLOB SILODEM_RUN_SRC CONFIGURE_DEPENDS src/run/*.cpp)
file(GLOB SILODEM_ANALYSIS_SRC CONFIGURE_DEPENDS src/analysis/*.cpp)
file(GLOB SILODEM_ENSEMBLE_SRC CONFIGURE_DEPENDS src/ensemble/*.cpp)
file(GLOB SILODEM_CLI_SRC CONFIGURE_DEPENDS src/cli/*.cpp)
list(REMOVE_ITEM SILODEM_CLI_SRC ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/main.cpp)

silodem_layer(silodem_core "" SOURCES ${SILODEM_CORE_SRC})
# Provenance fixed at configure time (core/provenance.hpp): version, git commit ("unknown" outside a clone,
# "-dirty" with uncommitted changes to tracked files), compiler and flags.
set(SILODEM_GIT_COMMIT "unknown")
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/.git")
  execute_process(COMMAND ${GIT_EXECUTABLE} -C ${CMAKE_CURRENT_SOURCE_DIR} rev-parse HEAD
    OUTPUT_VARIABLE _commit OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _rc ERROR_QUIET)
  if(_rc EQUAL 0 AND _commit)
    set(SILODEM_GIT_COMMIT "${_commit}")
    execute_process(COMMAND ${GIT_EXECUTABLE} -C ${CMAKE_CURRENT_SOURCE_DIR} status --porcelain --untracked-files=no
      OUTPUT_VARIABLE _dirty OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(_dirty)
      string(APPEND SILODEM_GIT_COMMIT "-dirty")
    endif()
  endif()
endif()
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_bt}}" SILODEM_BUILD_FLAGS)
set_source_files_properties(src/core/provenance.cpp PROPERTIES COMPILE_DEFINITIONS
  "SILODEM_BUILD_VERSION=\"${PROJECT_VERSION}\";SILODEM_BUILD_GIT_COMMIT=\"${SILODEM_GIT_COMMIT}\";SILODEM_BUILD_COMPILER=\"${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}\";SILODEM_BUILD_FLAGS=\"${SILODEM_BUILD_FLAGS}\";SILODEM_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")
target_link_libraries(silodem_core PRIVATE tomlplusplus::tomlplusplus)
silodem_layer(silodem_engine silodem_core SOURCES ${SILODEM_ENGINE_SRC})
target_link_libraries(silodem_engine PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
silodem_layer(silodem_kernels silodem_engine SOURCES ${SILODEM_KERNELS_SRC})
# ISA flags only on the kernel files that need them, so the binary runs on any x86-64.
set_source_files_properties(kernels/avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
set_source_files_properties(kernels/avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512vl;-mavx2;-mfma")
silodem_layer(silodem_sim silodem_kernels SOURCES ${SILODEM_SIM_SRC})
silodem_layer(silodem_run silodem_sim SOURCES ${SILODEM_RUN_SRC})
target_link_libraries(silodem_run PUBLIC nlohmann_json::nlohmann_json)
silodem_layer(silodem_analysis silodem_run SOURCES ${SILODEM_ANALYSIS_SRC})
target_include_directories(silodem_analysis PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(silodem_analysis PRIVATE ${HDF5_C_HL_LIBRARIES} ${HDF5_C_LIBRARIES})
silodem_layer(silodem_ensemble silodem_analysis SOURCES ${SILODEM_ENSEMBLE_SRC})
# The figures and the report are the Python package python/silodem, run by Debian's python3: the binary looks
# for it in the source tree, then where `cmake --install` puts it (a dist-packages folder Debian's python3
# searches under the prefix); SILODEM_PYTHON / SILODEM_PYTHONPATH override both at run time.
set(SILODEM_PYTHON_INSTALL_SUBDIR "lib/python3/dist-packages")
if(EXISTS /usr/bin/python3)
  execute_process(COMMAND /usr/bin/python3 -c "import sys; print(f'lib/python3.{sys.version_info.minor}/dist-packages')"
    OUTPUT_VARIABLE _py_subdir OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _py_rc)
  if(_py_rc EQUAL 0 AND _py_subdir)
    set(SILODEM_PYTHON_INSTALL_SUBDIR "${_py_subdir}")
  endif()
endif()
set(SILODEM_PYTHON_INSTALL_DIR "${SILODEM_PYTHON_INSTALL_SUBDIR}" CACHE STRING
  "where cmake --install puts the silodem Python package, relative to CMAKE_INSTALL_PREFIX")
set_source_files_properties(src/ensemble/python_tools.cpp PROPERTIES COMPILE_DEFINITIONS
  "SILODEM_PYTHON_SOURCE_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/python\";SILODEM_PYTHON_INSTALL_DIR=\"${CMAKE_INSTALL_PREFIX}/${SILODEM_PYTHON_INSTALL_DIR}\"")
target_link_libraries(silodem_ensemble PRIVATE tomlplusplus::tomlplusplus)
if(MPI_CXX_FOUND)
  target_link_libraries(silodem_ensemble PRIVATE MPI::MPI_CXX)
  target_compile_definitions(silodem_ensemble PUBLIC SILODEM_HAVE_MPI=1)
endif()
silodem_layer(silodem_cli silodem_ensemble SOURCES ${SILODEM_CLI_SRC})
target_link_libraries(silodem_cli PUBLIC CLI11::CLI11)

add_executable(silodem src/cli/main.cpp)
target_link_libraries(silodem PRIVATE silodem_cli)

if(BUILD_TESTING)
enable_testing()
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB_RECURSE SILODEM_TESTS CONFIGURE_DEPENDS tests/*/test_*.cpp)
add_executable(silodem_tests ${SILODEM_TESTS} tests/support/emulated_kernels.cpp)
# The emulated AVX-512 kernels pass SIMDe vectors by value without -mavx512f: both compilers warn (-Wpsabi) that the
# ABI would differ, on every line of the kernel; the file's functions never cross a compiled-with-AVX boundary.
set_source_files_properties(tests/support/emulated_kernels.cpp PROPERTIES COMPILE_OPTIONS -Wno-psabi)
target_link_libraries(silodem_tests PRIVATE silodem_cli GTest::gtest_main)
target_include_directories(silodem_tests PRIVATE tests)
target_compile_definitions(silodem_tests PRIVATE
  SILODEM_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}" SILODEM_BINARY="$<TARGET_FILE:silodem>")
add_dependencies(silodem_tests silodem)
gtest_discover_tests(silodem_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
# cmake --install into a scratch prefix, then examples/consumer built against it with find_package(silodem).
add_test(NAME InstallConsumer COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/install/install_consumer.sh
  ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(InstallConsumer PROPERTIES TIMEOUT 600)
endif()

if(SILODEM_BUILD_BENCHMARKS)
find_package(benchmark REQUIRED)
file(GLOB SILODEM_BENCH CONFIGURE_DEPENDS bench/bench_*.cpp)
endif()
if(SILODEM_BUILD_BENCHMARKS AND SILODEM_BENCH)
  add_executable(silodem_bench ${SILODEM_BENCH})
  target_link_libraries(silodem_bench PRIVATE silodem_cli benchmark::benchmark)
  target_include_directories(silodem_bench PRIVATE tests)
  target_compile_definitions(silodem_bench PRIVATE SILODEM_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endif()
if(SILODEM_BUILD_BENCHMARKS)
  # bench/compare_lammps_history.sh: silodem's contact law with history along prescribed paths (a plain program)
  add_executable(silodem_history_pair bench/history_pair.cpp)
  target_link_libraries(silodem_history_pair PRIVATE silodem_sim)
  target_compile_options(silodem_history_pair PRIVATE -Wall -Wextra)
endif()

# cmake --install: the binary, every layer library, the headers (include/silodem/<layer>/...), the package
# config (find_package(silodem) -> silodem::silodem, all layers) and the Python package where Debian's
# python3 looks under the prefix (SILODEM_PYTHON_INSTALL_DIR).
add_library(silodem_all INTERFACE)
target_link_libraries(silodem_all INTERFACE ${SILODEM_LAYERS})
set_target_properties(silodem_all PROPERTIES EXPORT_NAME silodem)
install(TARGETS silodem RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ${SILODEM_LAYERS} silodem_all EXPORT silodemTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY src/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/silodem FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY kernels/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/silodem/kernels FILES_MATCHING PATTERN "*.hpp")
install(EXPORT silodemTargets NAMESPACE silodem:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/silodem)
# The HDF5 files silodem_analysis links (privately, so the exported targets name them): the package config checks
# they are still there instead of running FindHDF5, whose C probe fails in a C++-only consumer.
set(SILODEM_HDF5_LINKED ${HDF5_C_HL_LIBRARIES} ${HDF5_C_LIBRARIES})
configure_package_config_file(cmake/silodemConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/silodemConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/silodem PATH_VARS SILODEM_PYTHON_INSTALL_DIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/silodemConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/silodemConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/silodemConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/silodem)
install(DIRECTORY python/silodem DESTINATION ${SILODEM_PYTHON_INSTALL_DIR} PATTERN __pycache__ EXCLUDE)

# Extra CMake pieces owned by other files (fuzzers, MPI tests) are included when present.
file(GLOB SILODEM_CMAKE_PARTS CONFIGURE_DEPENDS cmake/*.cmake)
foreach(part ${SILODEM_CMAKE_PARTS})
  include(${part})
endforeach()
