#include "quadtrack/plant/actuation.hpp"

#include <algorithm>
#include <cmath>

namespace quadtrack::plant {

Actuation::Actuation(double delay_s, double lag_s, double rate_hz) : lag_s_(lag_s) {
  line_.assign(static_cast<std::size_t>(std::lround(delay_s * rate_hz)), Actuated{});
}

void Actuation::reset() {
  std::fill(line_.begin(), line_.end(), Actuated{});
  head_ = 0;
  acting_ = Actuated{};
}

const Actuated& Actuation::advance(const Actuated& commanded, double h) {
  Actuated delayed = commanded;
  if (!line_.empty()) {
    delayed = line_[head_];
    line_[head_] = commanded;
    head_ = (head_ + 1) % line_.size();
  }
  if (lag_s_ > 0.0) {
    // Exact discretisation of du/dt = (u_cmd - u) / tau over h.
    const double a = std::exp(-h / lag_s_);
    acting_.u = a * acting_.u + (1.0 - a) * delayed.u;
  } else {
    acting_.u = delayed.u;
  }
  acting_.hover = delayed.hover;
  return acting_;
}

}  // namespace quadtrack::plant
