#include "pkbarrier/levelset/hamiltonian.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace pkbarrier::levelset {

IsotropicHamiltonian::IsotropicHamiltonian(int dims, double speed) : dims_(dims), speed_(speed) {
  if (dims < 1 || dims > 5) {
    throw std::invalid_argument("IsotropicHamiltonian: dims must be in [1, 5] (got " + std::to_string(dims) + ")");
  }
  if (!std::isfinite(speed) || speed < 0.0) {
    throw std::invalid_argument("IsotropicHamiltonian: speed must be finite and >= 0 (got " +
                                std::to_string(speed) + ")");
  }
}

double IsotropicHamiltonian::Evaluate(const double* /*x*/, const double* p) const {
  double s = 0.0;
  for (int i = 0; i < dims_; ++i) s += p[i] * p[i];
  return -speed_ * std::sqrt(s);
}

void IsotropicHamiltonian::PartialMaxMagnitudes(const double* /*x*/, const double* /*p_lo*/,
                                                const double* /*p_hi*/, double* alpha) const {
  for (int i = 0; i < dims_; ++i) alpha[i] = speed_;
}

}  // namespace pkbarrier::levelset
