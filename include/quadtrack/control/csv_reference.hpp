// A recorded trajectory: rows `t,x,y,z,psi` (header row optional), linearly
// interpolated; the derivative is the slope of the current interval. Holds
// the first row before it and the last after it (segment 1, finished).
#pragma once

#include <istream>
#include <string>
#include <vector>

#include "quadtrack/control/reference/reference.hpp"

namespace quadtrack::control {

class CsvReference final : public Reference {
 public:
  struct Row {
    double t;
    Target w;
  };
  // Rows sorted by strictly increasing t, at least one. Throws std::invalid_argument.
  explicit CsvReference(std::vector<Row> rows);
  // Parses CSV text; throws std::invalid_argument naming the line.
  static CsvReference parse(std::istream& in);
  // Reads a regular file of at most config::kMaxDataFileBytes (anything else is
  // refused unread, config/bounded_file.hpp); throws std::invalid_argument.
  static CsvReference load(const std::string& path);

  ReferenceSample sample(double t) const override;
  const char* name() const override { return "csv"; }
  bool known_in_advance() const override { return true; }
  double duration_s() const { return rows_.back().t; }

 private:
  std::vector<Row> rows_;
};

}  // namespace quadtrack::control
