#pragma once
// e^A for small fixed-size matrices, allocation-free: scaling and squaring with a Taylor series.

#include <Eigen/Core>
#include <cmath>

namespace rispa::model::detail {

template <typename Matrix>
Matrix matrix_exponential(const Matrix& a) noexcept {
  constexpr int kTerms = 18;  // truncation error below 1e-20 at the scaled norm 0.5
  constexpr double kScaledNorm = 0.5;
  const double norm = a.cwiseAbs().rowwise().sum().maxCoeff();
  const int squarings = norm > kScaledNorm ? static_cast<int>(std::ceil(std::log2(norm / kScaledNorm))) : 0;
  const Matrix scaled = a * std::ldexp(1.0, -squarings);
  Matrix term = Matrix::Identity();
  Matrix sum = Matrix::Identity();
  for (int k = 1; k <= kTerms; ++k) {
    term = (term * scaled) / static_cast<double>(k);
    sum += term;
  }
  for (int s = 0; s < squarings; ++s) sum = (sum * sum).eval();
  return sum;
}

}  // namespace rispa::model::detail
