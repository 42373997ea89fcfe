// The AT sequence counter. The session is its one owner: every command of
// every datagram takes the next number, in send order (docs/protocols/ardrone.md §2.1).
#pragma once

#include <cstdint>

namespace quadtrack::ardrone {

class SequenceCounter {
 public:
  // A new session with the drone starts again at 1.
  void reset() { last_ = 0; }
  std::uint32_t last() const { return last_; }

  // Calls `append(seq)` with the next number and consumes it only if the
  // command was written (an AtBatch append that returns true).
  template <typename Append>
  bool append(Append&& append) {
    if (!append(last_ + 1)) return false;
    ++last_;
    return true;
  }

 private:
  std::uint32_t last_ = 0;
};

}  // namespace quadtrack::ardrone
