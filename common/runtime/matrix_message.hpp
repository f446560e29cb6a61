#pragma once
/// Eigen matrices and vectors <-> the fixed arrays of the message structs (matrices row-major, as
/// idl/daisy.idl says), the one set of helpers every service uses.

#include <Eigen/Core>
#include <array>
#include <cstddef>

namespace daisy::runtime {

/// A fixed-size matrix as a row-major array: 3x3 -> std::array<double, 9>, 6x6 -> std::array<double, 36>.
template <class M>
std::array<double, static_cast<std::size_t>(M::RowsAtCompileTime * M::ColsAtCompileTime)> rowMajor(const M& m) {
  std::array<double, static_cast<std::size_t>(M::RowsAtCompileTime * M::ColsAtCompileTime)> out{};
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c) out[static_cast<std::size_t>(r * m.cols() + c)] = m(r, c);
  return out;
}

inline Eigen::Matrix3d matrixFromRowMajor(const std::array<double, 9>& a) {
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = a[static_cast<std::size_t>(3 * r + c)];
  return m;
}

inline std::array<double, 3> asArray(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
inline Eigen::Vector3d asVector(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

}  // namespace daisy::runtime
