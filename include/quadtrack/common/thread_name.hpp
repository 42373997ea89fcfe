// Names the calling thread as `top -H`, `ps -L` and /proc/PID/task/*/comm show
// it (Linux: at most 15 characters; longer names are cut). The daemon's threads
// are listed by these names in docs/architecture.md, which a test holds to what
// a running quadtrackd has.
#pragma once

#include <pthread.h>

#include <cstring>

namespace quadtrack {

inline void name_this_thread(const char* name) {
  char cut[16] = {};
  std::strncpy(cut, name, sizeof cut - 1);
  ::pthread_setname_np(::pthread_self(), cut);  // fails only for a name over 15: cut above
}

}  // namespace quadtrack
