// Restart-free GMRES with a fixed iteration budget (Ohtsuka's CGMRES runs a
// few iterations per update, warm-started from the last solution). All storage
// is allocated at construction; solve() allocates nothing.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

namespace quadtrack::control::detail {

// Dot product with 16 independent sums and a tree at the end (vectorises and
// hides the FMA latency; Eigen's dynamic-size reductions also trip a g++ 12
// false -Wmaybe-uninitialized with AVX-512).
inline double dot(const double* a, const double* b, int n) {
  double acc[16] = {};
  int i = 0;
  for (; i + 16 <= n; i += 16) {
    for (int k = 0; k < 16; ++k) acc[k] += a[i + k] * b[i + k];
  }
  for (; i + 4 <= n; i += 4) {
    for (int k = 0; k < 4; ++k) acc[k] += a[i + k] * b[i + k];
  }
  for (; i < n; ++i) acc[0] += a[i] * b[i];
  for (int k = 0; k < 8; ++k) acc[k] += acc[k + 8];
  for (int k = 0; k < 4; ++k) acc[k] += acc[k + 4];
  return (acc[0] + acc[2]) + (acc[1] + acc[3]);
}

inline double norm(const double* a, int n) { return std::sqrt(dot(a, a, n)); }

// True if no element is NaN or infinite (a * 0 is NaN exactly for those).
inline bool all_finite(const double* a, int n) {
  double acc[8] = {};
  int i = 0;
  for (; i + 8 <= n; i += 8) {
    for (int k = 0; k < 8; ++k) acc[k] += a[i + k] * 0.0;
  }
  for (; i < n; ++i) acc[0] += a[i] * 0.0;
  double sum = 0;
  for (int k = 0; k < 8; ++k) sum += acc[k];
  return sum == 0.0;
}

class Gmres {
 public:
  using Vector = Eigen::Map<Eigen::VectorXd>;
  using ConstVector = Eigen::Map<const Eigen::VectorXd>;

  Gmres(int dim, int max_iterations)
      : dim_(dim),
        kmax_(std::min(max_iterations, dim)),
        basis_(static_cast<std::size_t>(dim) * (kmax_ + 1)),
        hessenberg_(static_cast<std::size_t>(kmax_ + 1) * kmax_),
        cs_(kmax_),
        sn_(kmax_),
        g_(kmax_ + 1),
        y_(kmax_),
        z_(dim) {}

  int dim() const { return dim_; }
  int max_iterations() const { return kmax_; }

  // Improves x towards A x = b with at most `iterations` (<= max_iterations())
  // Arnoldi steps on A M (right preconditioning); matvec(in, out) writes A in
  // and precondition(in, out) writes M in to out (all dim() long, out != in).
  // x is the initial guess on entry and r0 = b - A x must already be in
  // initial_residual() (callers often get it cheaper than b and A x apart).
  // Returns the steps done; `residual` is the estimate ||b - A x|| at the end.
  double* initial_residual() { return basis_.data(); }

  template <typename MatVec, typename Preconditioner>
  int solve(MatVec&& matvec, Preconditioner&& precondition, double* x, int iterations,
            double& residual) {
    iterations = std::min(iterations, kmax_);
    Vector xv(x, dim_);
    Vector v0 = column(0);
    const double beta = norm(v0.data(), dim_);
    residual = beta;
    if (!(beta > 0) || !std::isfinite(beta)) return 0;
    v0 /= beta;
    for (int i = 0; i <= kmax_; ++i) g_[i] = 0;
    g_[0] = beta;

    int k = 0;
    for (; k < iterations; ++k) {
      Vector w = column(k + 1);
      precondition(column(k).data(), z_.data());
      matvec(z_.data(), w.data());
      // Modified Gram-Schmidt.
      for (int j = 0; j <= k; ++j) {
        const Vector vj = column(j);
        const double hjk = dot(w.data(), vj.data(), dim_);
        h(j, k) = hjk;
        w -= hjk * vj;
      }
      const double wnorm = norm(w.data(), dim_);
      h(k + 1, k) = wnorm;
      // Apply the previous rotations to the new column, then zero h(k+1, k).
      for (int j = 0; j < k; ++j) {
        const double a = h(j, k);
        const double c = h(j + 1, k);
        h(j, k) = cs_[j] * a + sn_[j] * c;
        h(j + 1, k) = -sn_[j] * a + cs_[j] * c;
      }
      const double a = h(k, k);
      const double c = h(k + 1, k);
      const double r = std::sqrt(a * a + c * c);
      if (!(r > 0) || !std::isfinite(r)) break;  // singular or not finite: keep what we have
      cs_[k] = a / r;
      sn_[k] = c / r;
      h(k, k) = r;
      h(k + 1, k) = 0;
      g_[k + 1] = -sn_[k] * g_[k];
      g_[k] = cs_[k] * g_[k];
      residual = std::abs(g_[k + 1]);
      if (!(wnorm > kBreakdown * beta)) {  // exact solution in the Krylov space
        ++k;
        break;
      }
      w /= wnorm;
    }
    if (k == 0) return 0;
    // Back substitution of the k x k triangular system, then x += M V y.
    for (int i = k - 1; i >= 0; --i) {
      double sum = g_[i];
      for (int j = i + 1; j < k; ++j) sum -= h(i, j) * y_[j];
      y_[i] = sum / h(i, i);
    }
    Vector vy = column(0);  // V y overwrites v_0, which is no longer needed
    vy *= y_[0];
    for (int i = 1; i < k; ++i) vy += y_[i] * column(i);
    precondition(vy.data(), z_.data());
    xv += Vector(z_.data(), dim_);
    return k;
  }

 private:
  static constexpr double kBreakdown = 1e-14;

  Vector column(int j) { return Vector(basis_.data() + static_cast<std::size_t>(j) * dim_, dim_); }
  double& h(int row, int col) {
    return hessenberg_[static_cast<std::size_t>(col) * (kmax_ + 1) + row];
  }

  int dim_;
  int kmax_;
  std::vector<double> basis_;       // dim x (kmax + 1), column-major
  std::vector<double> hessenberg_;  // (kmax + 1) x kmax, column-major
  std::vector<double> cs_, sn_, g_, y_;
  std::vector<double> z_;  // M v
};

}  // namespace quadtrack::control::detail
