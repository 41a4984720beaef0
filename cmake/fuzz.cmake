# Owns: the libFuzzer targets fuzz_config and fuzz_checkpoint (tests/fuzz/), built with -DSILODEM_FUZZ=ON
# and clang, with ASan + UBSan. Not here: running them (.ci/test-all: ~60 s each), the corpora (tests/fuzz/).
if(SILODEM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SILODEM_FUZZ=ON needs clang: -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(SILODEM_FUZZ_SAN address,undefined)
  # The layer libraries are instrumented for coverage too, so the fuzzer sees inside the parsers; everything that links
  # it gets the sanitizer runtimes.
  foreach(layer ${SILODEM_LAYERS})
    target_compile_options(${layer} PRIVATE -fsanitize=fuzzer-no-link,${SILODEM_FUZZ_SAN} -fno-omit-frame-pointer
                                            -fno-sanitize-recover=undefined)
    target_link_options(${layer} INTERFACE -fsanitize=${SILODEM_FUZZ_SAN})
  endforeach()
  foreach(name config checkpoint)
    add_executable(fuzz_${name} tests/fuzz/fuzz_${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE silodem_cli)
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,${SILODEM_FUZZ_SAN} -fno-sanitize-recover=undefined)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,${SILODEM_FUZZ_SAN})
  endforeach()
endif()
