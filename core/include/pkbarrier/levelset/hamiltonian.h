// The Hamiltonian of a differential game for the level-set solver (issue 4; SPEC §6).
//
// For dynamics ẋ = f(x, u, d) with the control u minimising and the disturbance d
// maximising (P minimises the value, E maximises it), the HJI Hamiltonian is
//   H(x, p) = min_u max_d p · f(x, u, d),   p = ∇V.
// The Lax–Friedrichs scheme also needs per-dimension dissipation bounds ("partial max
// magnitudes", hj_reachability's Dynamics.partial_max_magnitudes):
//   α_i(x) ≥ max over p in the box [p_lo, p_hi] of |∂H/∂p_i(x, p)|,
// for separable (control-affine) games α_i(x) = max_{u,d} |f_i(x, u, d)| suffices.
// Larger α is stable but more diffusive; α below the true bound can oscillate or blow up.
//
// Units: x in the grid's units, p in value units per coordinate unit; H in value units per
// unit time; α_i in coordinate units per unit time.
//
// Thread-safety: implementations must allow concurrent calls of the const methods (the
// solver calls them from all its threads); keep them free of mutable state.
#ifndef PKBARRIER_LEVELSET_HAMILTONIAN_H_
#define PKBARRIER_LEVELSET_HAMILTONIAN_H_

#include <cstddef>

#include "pkbarrier/levelset/grid.h"

namespace pkbarrier::levelset {

class Hamiltonian {
 public:
  virtual ~Hamiltonian() = default;
  // Number of state dimensions (= the grid's dims()).
  virtual int dims() const = 0;
  // H(x, p); x and p have dims() entries.
  virtual double Evaluate(const double* x, const double* p) const = 0;
  // Writes α_i for i < dims() into alpha, for gradients in [p_lo, p_hi] (componentwise).
  virtual void PartialMaxMagnitudes(const double* x, const double* p_lo, const double* p_hi,
                                    double* alpha) const = 0;
  // True if PartialMaxMagnitudes ignores the gradient box (α depends on x only, as for
  // control-affine games bounded by max |f_i|): the solver then evaluates α once per node
  // and reuses it for every stage.
  virtual bool DissipationIndependentOfGradient() const { return false; }

  // Optional per-node precomputation of quantities that depend on x only (e.g. cos ψ, sin ψ):
  // the solver keeps NodeCacheSize() doubles per node, fills them once with FillNodeCache and
  // then calls EvaluateCached, which must equal Evaluate(x, p) (up to rounding).
  virtual int NodeCacheSize() const { return 0; }
  virtual void FillNodeCache(const double* /*x*/, double* /*cache*/) const {}
  virtual double EvaluateCached(const double* x, const double* /*cache*/, const double* p) const {
    return Evaluate(x, p);
  }
  // True if FillNodeCache reads x[dims() − 1] only (the last, contiguous coordinate): the
  // solver then keeps one cache entry per node of that dimension (the entries repeat along
  // the others) instead of one per grid node, and passes the same entries for every line.
  virtual bool NodeCacheDependsOnLastCoordinateOnly() const { return false; }

  // H at the n nodes of one grid line along the last (contiguous) dimension, the solver's
  // hot path: node k has the coordinates (x[0], …, x[dims()−2], last[k]) (x[dims()−1] is
  // ignored) and the gradient (p[0][k], …, p[dims()−1][k]); `cache` holds the nodes'
  // NodeCacheSize() doubles (node k's at cache + k·NodeCacheSize()), null when that is 0.
  // Writes h[k] = EvaluateCached (or Evaluate) for node k. The default loops over the nodes
  // with those; override it with a loop the compiler can vectorise (no virtual call a node).
  virtual void EvaluateLine(const double* x, const double* last, int n, const double* const* p,
                            const double* cache, double* h) const;
  // EvaluateLine for `rows` such lines that differ only in coordinate `dim` (< dims() − 1):
  // line r has x[dim] = coordinates[r], the gradients p[d] + r·n, the cache cache + r·cache_stride
  // (doubles; 0 when the lines share it) and writes h + r·n. The default calls EvaluateLine line
  // by line; override it where the lines share work (what does not depend on x[dim]).
  virtual void EvaluateLines(const double* x, int dim, const double* coordinates, int rows, const double* last, int n,
                             const double* const* p, const double* cache, std::size_t cache_stride, double* h) const;

 protected:
  // EvaluateLines' walk over its lines: line(x_r, p_r, cache_r, h_r) for r = 0..rows − 1, with
  // x_r = x but x_r[dim] = coordinates[r] and the pointers of line r.
  template <typename Line>
  void ForEachLineOfLines(const double* x, int dim, const double* coordinates, int rows, int n,
                          const double* const* p, const double* cache, std::size_t cache_stride, double* h,
                          Line&& line) const {
    const int d_count = dims();
    double line_x[Grid::kMaxDims];
    const double* line_p[Grid::kMaxDims];
    for (int d = 0; d < d_count; ++d) line_x[d] = x[d];
    for (int r = 0; r < rows; ++r) {
      const std::size_t at = static_cast<std::size_t>(r) * static_cast<std::size_t>(n);
      line_x[dim] = coordinates[r];
      for (int d = 0; d < d_count; ++d) line_p[d] = p[d] + at;
      line(line_x, line_p, cache == nullptr ? nullptr : cache + static_cast<std::size_t>(r) * cache_stride, h + at);
    }
  }
};

// ẋ = u with ‖u‖₂ ≤ speed, u minimising (it steers into the target): H = −speed·‖p‖₂ and
// α_i = speed. The backward reachable tube of a target {l ≤ 0} with l a signed distance is
// {x : dist(x, target) ≤ speed·T}, the closed-form oracle of the solver tests.
class IsotropicHamiltonian final : public Hamiltonian {
 public:
  // Throws std::invalid_argument unless 1 ≤ dims ≤ 5 and speed ≥ 0 (finite).
  IsotropicHamiltonian(int dims, double speed);
  int dims() const override { return dims_; }
  double Evaluate(const double* x, const double* p) const override;
  void PartialMaxMagnitudes(const double* x, const double* p_lo, const double* p_hi,
                            double* alpha) const override;
  bool DissipationIndependentOfGradient() const override { return true; }

 private:
  int dims_;
  double speed_;
};

}  // namespace pkbarrier::levelset

#endif  // PKBARRIER_LEVELSET_HAMILTONIAN_H_
