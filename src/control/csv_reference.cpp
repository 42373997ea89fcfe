#include "quadtrack/control/csv_reference.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "quadtrack/config/bounded_file.hpp"

namespace quadtrack::control {
namespace {

// Splits one CSV line into numbers; false if a field is not a number.
bool parse_numbers(const std::string& line, std::vector<double>& out) {
  out.clear();
  std::size_t start = 0;
  while (start <= line.size()) {
    std::size_t end = line.find(',', start);
    if (end == std::string::npos) end = line.size();
    std::size_t a = start, b = end;
    while (a < b && (line[a] == ' ' || line[a] == '\t')) ++a;
    while (b > a && (line[b - 1] == ' ' || line[b - 1] == '\t' || line[b - 1] == '\r')) --b;
    double value = 0;
    const auto [ptr, ec] = std::from_chars(line.data() + a, line.data() + b, value);
    if (ec != std::errc() || ptr != line.data() + b || a == b) return false;
    out.push_back(value);
    start = end + 1;
  }
  return true;
}

}  // namespace

CsvReference::CsvReference(std::vector<Row> rows) : rows_(std::move(rows)) {
  if (rows_.empty()) throw std::invalid_argument("trajectory has no rows");
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    if (!std::isfinite(rows_[i].t) || !rows_[i].w.allFinite())
      throw std::invalid_argument("row " + std::to_string(i + 1) + " is not finite");
    if (i > 0 && !(rows_[i].t > rows_[i - 1].t))
      throw std::invalid_argument("row " + std::to_string(i + 1) + ": t must increase");
  }
}

CsvReference CsvReference::parse(std::istream& in) {
  std::vector<Row> rows;
  std::vector<double> fields;
  std::string line;
  int line_number = 0;
  bool header_skipped = false;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    if (!parse_numbers(line, fields)) {
      if (rows.empty() && !header_skipped) {  // the header row
        header_skipped = true;
        continue;
      }
      throw std::invalid_argument("line " + std::to_string(line_number) + ": not a number row");
    }
    if (fields.size() != 5)
      throw std::invalid_argument("line " + std::to_string(line_number) +
                                  ": expected 5 columns t,x,y,z,psi");
    rows.push_back({fields[0], Target(fields[1], fields[2], fields[3], fields[4])});
  }
  return CsvReference(std::move(rows));  // checks order; rows counted from the first data row
}

CsvReference CsvReference::load(const std::string& path) {
  // A config names this file: a FIFO, /dev/zero or a huge file is refused, as for configs.
  std::string text;
  std::string error;
  if (!config::read_bounded_file(path, config::kMaxDataFileBytes, text, error))
    throw std::invalid_argument(error);
  std::istringstream in(std::move(text));
  return parse(in);
}

ReferenceSample CsvReference::sample(double t) const {
  ReferenceSample s;
  if (t <= rows_.front().t) {
    s.w = rows_.front().w;
    return s;
  }
  if (t >= rows_.back().t) {
    s.w = rows_.back().w;
    s.segment = 1;
    s.finished = true;
    return s;
  }
  // First row after t; rows_ is sorted, so the interval is [i-1, i].
  const auto it = std::upper_bound(rows_.begin(), rows_.end(), t,
                                   [](double value, const Row& row) { return value < row.t; });
  const Row& b = *it;
  const Row& a = *(it - 1);
  const double span = b.t - a.t;
  s.w = a.w + (t - a.t) / span * (b.w - a.w);
  s.w_dot = (b.w - a.w) / span;
  return s;
}

}  // namespace quadtrack::control
