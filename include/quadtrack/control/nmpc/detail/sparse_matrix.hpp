// A small matrix with a compile-time sparsity pattern: the values of a dense
// Jacobian gathered at the pattern's entries, and products that touch only
// those (unrolled, constant indices). The tangent sweeps of the CGMRES run on
// these instead of dense 6x6 products.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <utility>

namespace quadtrack::control::detail {

struct Entry {
  int row;
  int col;
};

template <int Rows, int Cols, auto Pattern>
class SparseMatrix {
 public:
  static constexpr std::size_t nnz = Pattern.size();

  // Index of (row, col) in the pattern; fails to compile if it is not there.
  template <int row, int col>
  static consteval std::size_t index() {
    for (std::size_t k = 0; k < nnz; ++k) {
      if (Pattern[k].row == row && Pattern[k].col == col) return k;
    }
    throw "entry not in the pattern";
  }

  template <typename Dense>
  void gather(const Dense& m) {
    for (std::size_t k = 0; k < nnz; ++k) values_[k] = m(Pattern[k].row, Pattern[k].col);
  }

  // True if every entry of m outside the pattern is exactly zero.
  template <typename Dense>
  static bool covers(const Dense& m) {
    for (int r = 0; r < Rows; ++r) {
      for (int c = 0; c < Cols; ++c) {
        bool listed = false;
        for (const Entry& e : Pattern) listed = listed || (e.row == r && e.col == c);
        if (!listed && m(r, c) != 0.0) return false;
      }
    }
    return true;
  }

  template <int row, int col>
  double at() const {
    return values_[index<row, col>()];
  }

  // out += A x, on plain arrays (Cols and Rows long): the sweeps keep their
  // small vectors in registers, which mixed scalar/packet Eigen code does not.
  void add_product(const double* x, double* out) const {
    [&]<std::size_t... K>(std::index_sequence<K...>) {
      ((out[Pattern[K].row] += values_[K] * x[Pattern[K].col]), ...);
    }
    (std::make_index_sequence<nnz>{});
  }

  // out += A' y
  void add_transpose_product(const double* y, double* out) const {
    [&]<std::size_t... K>(std::index_sequence<K...>) {
      ((out[Pattern[K].col] += values_[K] * y[Pattern[K].row]), ...);
    }
    (std::make_index_sequence<nnz>{});
  }

 private:
  std::array<double, nnz> values_{};
};

}  // namespace quadtrack::control::detail
