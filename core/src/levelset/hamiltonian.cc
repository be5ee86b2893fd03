#include "pkbarrier/levelset/hamiltonian.h"

#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

#include "pkbarrier/levelset/grid.h"

namespace pkbarrier::levelset {

void Hamiltonian::EvaluateLine(const double* x, const double* last, int n, const double* const* p,
                               const double* cache, double* h) const {
  const int d_count = dims();
  const int cache_size = NodeCacheSize();
  double node[Grid::kMaxDims], gradient[Grid::kMaxDims];
  for (int d = 0; d + 1 < d_count; ++d) node[d] = x[d];
  for (int k = 0; k < n; ++k) {
    node[d_count - 1] = last[k];
    for (int d = 0; d < d_count; ++d) gradient[d] = p[d][k];
    h[k] = cache != nullptr ? EvaluateCached(node, cache + static_cast<std::ptrdiff_t>(k) * cache_size, gradient)
                            : Evaluate(node, gradient);
  }
}

void Hamiltonian::EvaluateLines(const double* x, int dim, const double* coordinates, int rows, const double* last,
                                int n, const double* const* p, const double* cache, std::size_t cache_stride,
                                double* h) const {
  ForEachLineOfLines(x, dim, coordinates, rows, n, p, cache, cache_stride, h,
                     [&](const double* line_x, const double* const* line_p, const double* line_cache, double* line_h) {
                       EvaluateLine(line_x, last, n, line_p, line_cache, line_h);
                     });
}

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
