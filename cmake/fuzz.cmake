# libFuzzer builds (tools/fuzz configures build-fuzz with clang++ and this ON).
# QUADTRACK_FUZZ=ON: every target gets libFuzzer's coverage instrumentation
# (-fsanitize=fuzzer-no-link) and ASan+UBSan (unless QUADTRACK_SANITIZE, of
# cmake/sanitize.cmake, already asks for them); test/fuzz adds one
# quadtrack-fuzz-<target> per fuzz target, linked with -fsanitize=fuzzer.
# The normal build (OFF) still builds each target with a replay main
# (quadtrack-fuzz-replay-<target>) that runs the kept corpus and crashes: ctest fuzz-regress.*.
option(QUADTRACK_FUZZ "libFuzzer targets (clang++ only) with ASan+UBSan" OFF)

if(QUADTRACK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "QUADTRACK_FUZZ=ON needs clang++ (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                        "configure with -DCMAKE_CXX_COMPILER=clang++ (tools/fuzz does)")
  endif()
  if(QUADTRACK_SANITIZE MATCHES "thread")
    message(FATAL_ERROR "QUADTRACK_FUZZ=ON runs under ASan: it does not combine with QUADTRACK_SANITIZE=thread")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
  set(quadtrack_fuzz_sanitizers "")
  if(NOT QUADTRACK_SANITIZE MATCHES "address")
    list(APPEND quadtrack_fuzz_sanitizers address)
  endif()
  if(NOT QUADTRACK_SANITIZE MATCHES "undefined")
    list(APPEND quadtrack_fuzz_sanitizers undefined)
  endif()
  if(quadtrack_fuzz_sanitizers)
    string(REPLACE ";" "," quadtrack_fuzz_sanitizers "${quadtrack_fuzz_sanitizers}")
    add_compile_options(-fsanitize=${quadtrack_fuzz_sanitizers})
    add_link_options(-fsanitize=${quadtrack_fuzz_sanitizers})
    # Asio's alloc-dealloc mismatch under ASan, handled as in cmake/sanitize.cmake.
    add_compile_definitions(ASIO_HAS_STD_ALIGNED_ALLOC=1)
    if(quadtrack_fuzz_sanitizers MATCHES "undefined")
      add_compile_options(-fno-sanitize-recover=undefined)
    endif()
  endif()
  if(NOT QUADTRACK_SANITIZE)
    # As the sanitizer build: -O1 compiles fast and runs well enough under ASan;
    # line tables for the crash reports; the asserts on (-UNDEBUG).
    add_compile_options(-fno-omit-frame-pointer -O1 -g1 -UNDEBUG)
  endif()
endif()
