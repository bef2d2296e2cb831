// SPDX-License-Identifier: AGPL-3.0-or-later
// 3-vectors and 3x3 matrices for io's geometry. io deliberately does not use Eigen: ITK 5.2 from
// Debian ships its own internal Eigen 3.3.9 (namespace Eigen, pulled in by ITK headers), and mixing
// it with Debian's Eigen 3.4 in one program is an ODR violation (AddressSanitizer caught it).
#pragma once
#include <algorithm>
#include <cmath>

namespace tetdrill::io::linalg {

/// A 3-vector (mm or voxel index units, as the caller says).
struct Vec3d {
  double v[3] = {0, 0, 0};
  Vec3d() = default;
  Vec3d(double x, double y, double z) : v{x, y, z} {}
  double& operator[](int i) { return v[i]; }
  double operator[](int i) const { return v[i]; }
  friend Vec3d operator+(const Vec3d& a, const Vec3d& b) {
    return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
  }
  friend Vec3d operator-(const Vec3d& a, const Vec3d& b) {
    return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  }
  friend Vec3d operator*(double s, const Vec3d& a) { return {s * a[0], s * a[1], s * a[2]}; }
  friend Vec3d operator*(const Vec3d& a, double s) { return s * a; }
  friend Vec3d operator/(const Vec3d& a, double s) { return {a[0] / s, a[1] / s, a[2] / s}; }
  Vec3d operator-() const { return {-v[0], -v[1], -v[2]}; }
  [[nodiscard]] double dot(const Vec3d& b) const { return v[0] * b[0] + v[1] * b[1] + v[2] * b[2]; }
  [[nodiscard]] Vec3d cross(const Vec3d& b) const {
    return {v[1] * b[2] - v[2] * b[1], v[2] * b[0] - v[0] * b[2], v[0] * b[1] - v[1] * b[0]};
  }
  [[nodiscard]] double norm() const { return std::sqrt(dot(*this)); }
  [[nodiscard]] Vec3d normalized() const {
    const double n = norm();
    return n > 0 ? (1.0 / n) * *this : *this;
  }
  [[nodiscard]] Vec3d cwiseMin(const Vec3d& b) const {
    return {std::min(v[0], b[0]), std::min(v[1], b[1]), std::min(v[2], b[2])};
  }
  [[nodiscard]] Vec3d cwiseMax(const Vec3d& b) const {
    return {std::max(v[0], b[0]), std::max(v[1], b[1]), std::max(v[2], b[2])};
  }
  [[nodiscard]] double sum() const { return v[0] + v[1] + v[2]; }
};

/// A 3x3 matrix, row-major: m(r, c).
struct Mat3d {
  double a[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  double& operator()(int r, int c) { return a[r][c]; }
  double operator()(int r, int c) const { return a[r][c]; }
  void setCol(int c, const Vec3d& x) {
    for (int r = 0; r < 3; ++r) a[r][c] = x[r];
  }
  [[nodiscard]] double determinant() const {
    return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
           a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
           a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  }
  /// Inverse by cofactors (the caller checks that the determinant is not zero).
  [[nodiscard]] Mat3d inverse() const {
    const double inv = 1.0 / determinant();
    Mat3d m;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        // cofactor of (c, r): the transpose of the cofactor matrix.
        const int r0 = (c + 1) % 3, r1 = (c + 2) % 3, c0 = (r + 1) % 3, c1 = (r + 2) % 3;
        m.a[r][c] = inv * (a[r0][c0] * a[r1][c1] - a[r0][c1] * a[r1][c0]);
      }
    }
    return m;
  }
  friend Vec3d operator*(const Mat3d& m, const Vec3d& x) {
    return {m.a[0][0] * x[0] + m.a[0][1] * x[1] + m.a[0][2] * x[2],
            m.a[1][0] * x[0] + m.a[1][1] * x[1] + m.a[1][2] * x[2],
            m.a[2][0] * x[0] + m.a[2][1] * x[1] + m.a[2][2] * x[2]};
  }
};

}  // namespace tetdrill::io::linalg
