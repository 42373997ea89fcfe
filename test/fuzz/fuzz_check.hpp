// FUZZ_CHECK: a broken invariant in a fuzz target stops the process with a
// trap (libFuzzer keeps the input as a crash; the replay main fails), after
// one line saying which invariant broke. Active in every build type.
#pragma once

#include <cstdio>

#define FUZZ_CHECK(condition)                                                                      \
  do {                                                                                             \
    if (!(condition)) {                                                                            \
      std::fprintf(stderr, "fuzz invariant broken: %s (%s:%d)\n", #condition, __FILE__, __LINE__); \
      std::fflush(stderr);                                                                         \
      __builtin_trap();                                                                            \
    }                                                                                              \
  } while (false)
