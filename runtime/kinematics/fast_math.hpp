// Small numeric kernels for the forward-kinematics loop: sine and cosine together, and 3x3 products
// on plain arrays (row-major), written out so the compiler keeps everything in registers.
#pragma once

#include <cmath>

namespace coplan::kinematics::detail {

constexpr double inverse_factorial(int n) {
  double f = 1;
  for (int i = 2; i <= n; ++i) f *= i;
  return 1 / f;
}

// Taylor coefficients, highest order first: sin r = r * sum kSin[i] r^(14-2i), cos r = sum kCos[i]
// r^(16-2i).
inline constexpr double kSin[8] = {
    -inverse_factorial(15), inverse_factorial(13), -inverse_factorial(11), inverse_factorial(9),
    -inverse_factorial(7),  inverse_factorial(5),  -inverse_factorial(3),  1.0};
inline constexpr double kCos[9] = {
    inverse_factorial(16),  -inverse_factorial(14), inverse_factorial(12),
    -inverse_factorial(10), inverse_factorial(8),   -inverse_factorial(6),
    inverse_factorial(4),   -inverse_factorial(2),  1.0};

// sin(x) and cos(x) for |x| < 1e5 to within a few ulp: x is reduced by the nearest multiple of pi/2
// (pi/2 split in two parts so the reduction stays exact), then Taylor series on [-pi/4, pi/4]
// (truncation error below 1e-16). Falls back to the library for larger arguments.
inline void sin_cos(double x, double& s, double& c) {
  if (!(std::abs(x) < 1e5)) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  constexpr double kTwoOverPi = 0.63661977236758134308;
  constexpr double kPiOver2Hi = 1.57079632673412561417;      // first 33 bits of pi/2
  constexpr double kPiOver2Lo = 6.07710050650619224932e-11;  // pi/2 - kPiOver2Hi
  const long long k = static_cast<long long>(x * kTwoOverPi + (x >= 0 ? 0.5 : -0.5));
  const double kd = static_cast<double>(k);
  const double r = (x - kd * kPiOver2Hi) - kd * kPiOver2Lo;
  const double r2 = r * r;
  double sr = 0, cr = 0;
#pragma GCC unroll 9
  for (double a : kSin) sr = sr * r2 + a;
#pragma GCC unroll 9
  for (double a : kCos) cr = cr * r2 + a;
  sr *= r;
  switch (k & 3) {
    case 0:
      s = sr;
      c = cr;
      break;
    case 1:
      s = cr;
      c = -sr;
      break;
    case 2:
      s = -sr;
      c = -cr;
      break;
    default:
      s = -cr;
      c = sr;
      break;
  }
}

// out = a * b for row-major 3x3 arrays; out must not alias a or b.
inline void mul3(const double* a, const double* b, double* out) {
  for (int i = 0; i < 3; ++i) {
    const double a0 = a[3 * i], a1 = a[3 * i + 1], a2 = a[3 * i + 2];
    out[3 * i] = a0 * b[0] + a1 * b[3] + a2 * b[6];
    out[3 * i + 1] = a0 * b[1] + a1 * b[4] + a2 * b[7];
    out[3 * i + 2] = a0 * b[2] + a1 * b[5] + a2 * b[8];
  }
}

// p += a * v for a row-major 3x3 array.
inline void mul_add3(const double* a, const double* v, double* p) {
  p[0] += a[0] * v[0] + a[1] * v[1] + a[2] * v[2];
  p[1] += a[3] * v[0] + a[4] * v[1] + a[5] * v[2];
  p[2] += a[6] * v[0] + a[7] * v[1] + a[8] * v[2];
}

}  // namespace coplan::kinematics::detail
