# Owns: silodem_tsan_tests, the test binary of the ThreadSanitizer step of .ci/test-all (build-tsan/): only the
# threaded tests that step runs (TSAN_FILTER there), so the TSan build compiles 2 test files, not all of
# tests/, and not the silodem binary. EXCLUDE_FROM_ALL: other builds never compile it.
# Not here: the TSan flags (the step's CMAKE_CXX_FLAGS, so every layer is instrumented), the suppressions
# (.ci/tsan.supp). A test added to TSAN_FILTER must have its file listed here.
if(BUILD_TESTING)
  add_executable(silodem_tsan_tests EXCLUDE_FROM_ALL tests/kernels/test_kernel_equivalence.cpp
    tests/run/test_threaded_resume.cpp tests/support/emulated_kernels.cpp)
  target_link_libraries(silodem_tsan_tests PRIVATE silodem_cli GTest::gtest_main)
  target_include_directories(silodem_tsan_tests PRIVATE tests)
  # SILODEM_BINARY only because tests/support/test_support.hpp names it; these tests never run the binary, so
  # it is not a dependency (a test here that runs it would fail: build the silodem target too).
  target_compile_definitions(silodem_tsan_tests PRIVATE
    SILODEM_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}" SILODEM_BINARY="$<TARGET_FILE:silodem>")
endif()
