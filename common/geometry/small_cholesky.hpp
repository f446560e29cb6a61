#pragma once
/// Cholesky factor A = L Lᵀ of a small fixed-size symmetric positive-definite matrix, with solve and
/// inverse. Eigen's LLT runs its dynamic-size blocked kernels even for a 6x6; these loops have
/// compile-time bounds and unroll (bench_geometry's BM_PlanarPose_Daisy measures the difference).

#include <Eigen/Core>
#include <cmath>

namespace daisy::geometry {

template <int N>
class SmallCholesky {
 public:
  using Matrix = Eigen::Matrix<double, N, N>;
  using Vector = Eigen::Matrix<double, N, 1>;

  /// Reads the lower triangle of `A`. ok() is false when a pivot is not positive (or not finite).
  explicit SmallCholesky(const Matrix& A) {
    // Reciprocals of the diagonal, kept: one division per column instead of one per entry.
    for (int j = 0; j < N; ++j) {
      double d = A(j, j);
      for (int k = 0; k < j; ++k) d -= L_(j, k) * L_(j, k);
      if (!(d > 0) || !std::isfinite(d)) {
        ok_ = false;
        return;
      }
      pivots_(j) = d;
      const double l = std::sqrt(d);
      L_(j, j) = l;
      inverse_diagonal_(j) = 1.0 / l;
      for (int i = j + 1; i < N; ++i) {
        double v = A(i, j);
        for (int k = 0; k < j; ++k) v -= L_(i, k) * L_(j, k);
        L_(i, j) = v * inverse_diagonal_(j);
      }
    }
    ok_ = true;
  }

  bool ok() const { return ok_; }
  /// The squared diagonal of L: a pivot vanishing against the largest marks a rank deficiency.
  const Vector& pivots() const { return pivots_; }

  Vector solve(const Vector& b) const {
    Vector y;
    for (int i = 0; i < N; ++i) {
      double v = b(i);
      for (int k = 0; k < i; ++k) v -= L_(i, k) * y(k);
      y(i) = v * inverse_diagonal_(i);
    }
    Vector x;
    for (int i = N - 1; i >= 0; --i) {
      double v = y(i);
      for (int k = i + 1; k < N; ++k) v -= L_(k, i) * x(k);
      x(i) = v * inverse_diagonal_(i);
    }
    return x;
  }

  /// A⁻¹ = L⁻ᵀ L⁻¹.
  Matrix inverse() const {
    Matrix L_inverse = Matrix::Zero();
    for (int j = 0; j < N; ++j) {
      L_inverse(j, j) = inverse_diagonal_(j);
      for (int i = j + 1; i < N; ++i) {
        double v = 0;
        for (int k = j; k < i; ++k) v -= L_(i, k) * L_inverse(k, j);
        L_inverse(i, j) = v * inverse_diagonal_(i);
      }
    }
    return L_inverse.transpose() * L_inverse;
  }

 private:
  Matrix L_;  // lower triangle only
  Vector inverse_diagonal_;
  Vector pivots_ = Vector::Zero();
  bool ok_ = false;
};

}  // namespace daisy::geometry
