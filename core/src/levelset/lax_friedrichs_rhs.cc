#include "lax_friedrichs_rhs.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pkbarrier/levelset/derivatives.h"
#include "pkbarrier/levelset/simd_clones.h"

namespace pkbarrier::levelset::detail {
namespace {

// For the n nodes of a row: average[d][k] = (D⁻_d + D⁺_d)/2 (the gradient H is evaluated at)
// and dissipation[k] = Σ_d α_d (D⁺_d − D⁻_d)/2, summed in d order from 0 (as LaxFriedrichs
// does); alpha_stride 0 repeats one α_d for every node (global dissipation).
PKB_LEVELSET_SIMD_CLONES
void RowGradientAndDissipation(int dims, std::size_t n, const double* const* dminus, const double* const* dplus,
                               const double* const* alpha, std::size_t alpha_stride, double* const* average,
                               double* dissipation) {
  for (std::size_t k = 0; k < n; ++k) dissipation[k] = 0.0;
  for (int d = 0; d < dims; ++d) {
    const double* m = dminus[d];
    const double* p = dplus[d];
    const double* a = alpha[d];
    double* avg = average[d];
    for (std::size_t k = 0; k < n; ++k) {
      avg[k] = 0.5 * (m[k] + p[k]);
      dissipation[k] += a[k * alpha_stride] * 0.5 * (p[k] - m[k]);
    }
  }
}

// ∂V/∂τ = min(0, H + dissipation) into out; returns false if any H + dissipation is not
// finite (std::min would hide a NaN).
PKB_LEVELSET_SIMD_CLONES
bool RowRate(std::size_t n, const double* hamiltonian, const double* dissipation, double* out) {
  constexpr double kLargest = std::numeric_limits<double>::max();
  bool finite = true;
  for (std::size_t k = 0; k < n; ++k) {
    const double flux = hamiltonian[k] + dissipation[k];
    finite &= std::abs(flux) <= kLargest;  // false for ±inf and NaN
    out[k] = flux < 0.0 ? flux : 0.0;
  }
  return finite;
}

}  // namespace

RowScratch::RowScratch(const Grid& grid, int ghosts, bool derivative_rows) {
  const int dims = grid.dims();
  n = static_cast<std::size_t>(grid.nodes(dims - 1));
  const std::size_t g = static_cast<std::size_t>(ghosts);
  padded.resize(n + 2 * g);
  line_differences.resize(3 * (n + 2 * g));
  ghost_lines.resize(2 * g * n);
  if (derivative_rows) derivatives.resize(2 * static_cast<std::size_t>(dims) * n);
  average.resize(static_cast<std::size_t>(dims) * n);
  alpha.resize(static_cast<std::size_t>(dims) * n);
  hamiltonian.resize(n);
  dissipation.resize(n);
}

LaxFriedrichsRhs::LaxFriedrichsRhs(const Grid& grid, const Hamiltonian& h, const LevelSetOptions& options,
                                   int threads)
    : grid_(grid), h_(h), options_(options), dims_(grid.dims()), last_(dims_ - 1),
      row_length_(static_cast<std::size_t>(grid.nodes(last_))), pool_(threads) {
  const std::size_t n = grid.size();
  for (int d = 0; d < dims_; ++d) {
    coordinates_[d].resize(static_cast<std::size_t>(grid.nodes(d)));
    for (int i = 0; i < grid.nodes(d); ++i) coordinates_[d][static_cast<std::size_t>(i)] = grid.Coordinate(d, i);
  }
  if (two_pass_) {
    for (int d = 0; d < dims_; ++d) {
      dm_[d].resize(n);
      dp_[d].resize(n);
    }
  }
  rows_ = n / row_length_;
  rows_per_slab_ = std::max<std::size_t>(1, kNodesPerSlab / row_length_);
  row_slabs_ = (rows_ + rows_per_slab_ - 1) / rows_per_slab_;
  node_slabs_ = (n + kNodesPerSlab - 1) / kNodesPerSlab;
  row_stats_.resize(row_slabs_);
  node_stats_.resize(node_slabs_);
  for (int t = 0; t < threads; ++t) scratch_.emplace_back(grid, GhostCells(options.spatial), !two_pass_);
  rate_job_ = [this](std::size_t s, int t) { RateJob(s, t); };
  derivative_job_ = [this](std::size_t s, int t) { DerivativeJob(s, t); };
  alpha_job_ = [this](std::size_t s, int) { AlphaJob(s); };
  if (fixed_alpha_) PrecomputeAlpha();
  if (cache_size_ > 0) FillCache();
}

double LaxFriedrichsRhs::Rhs(const double* v, double* out) {
  v_ = v;
  out_ = out;
  if (two_pass_) {
    pool_.Run(row_slabs_, derivative_job_);
    for (int d = 0; d < dims_; ++d) {
      box_lo_[d] = std::numeric_limits<double>::infinity();
      box_hi_[d] = -std::numeric_limits<double>::infinity();
    }
    for (std::size_t s = 0; s < row_slabs_; ++s) {
      for (int d = 0; d < dims_; ++d) {
        box_lo_[d] = std::min(box_lo_[d], row_stats_[s].lo[d]);
        box_hi_[d] = std::max(box_hi_[d], row_stats_[s].hi[d]);
      }
    }
    pool_.Run(node_slabs_, alpha_job_);
    for (int d = 0; d < dims_; ++d) alpha_global_[d] = 0.0;
    for (std::size_t s = 0; s < node_slabs_; ++s) {
      for (int d = 0; d < dims_; ++d) alpha_global_[d] = std::max(alpha_global_[d], node_stats_[s].hi[d]);
    }
  }
  pool_.Run(row_slabs_, rate_job_);
  double rate = 0.0;
  bool finite = true;
  for (std::size_t s = 0; s < row_slabs_; ++s) {
    rate = std::max(rate, row_stats_[s].rate);
    finite = finite && row_stats_[s].finite;
  }
  if (options_.dissipation == Dissipation::kGlobal) {
    rate = 0.0;
    for (int d = 0; d < dims_; ++d) rate += alpha_global_[d] / grid_.spacing(d);
  } else if (fixed_alpha_) {
    rate = fixed_local_rate_;
  }
  if (!finite || !std::isfinite(rate)) return std::numeric_limits<double>::quiet_NaN();
  return rate;
}

double LaxFriedrichsRhs::MaxAbsDifference(const double* a, const double* b) {
  diff_a_ = a;
  diff_b_ = b;
  pool_.Run(node_slabs_, [this](std::size_t s, int) {
    const std::size_t begin = s * kNodesPerSlab, end = std::min(grid_.size(), begin + kNodesPerSlab);
    double m = 0.0;
    for (std::size_t i = begin; i < end; ++i) m = std::max(m, std::abs(diff_a_[i] - diff_b_[i]));
    node_stats_[s].rate = m;
  });
  double m = 0.0;
  for (std::size_t s = 0; s < node_slabs_; ++s) m = std::max(m, node_stats_[s].rate);
  return m;
}

void LaxFriedrichsRhs::PrecomputeAlpha() {
  const bool local = options_.dissipation == Dissipation::kLocal;
  if (local) {
    for (int d = 0; d < dims_; ++d) alpha_node_[d].resize(grid_.size());
  }
  pool_.Run(node_slabs_, [this, local](std::size_t s, int) {
    double amax[Grid::kMaxDims] = {}, rate = 0.0;
    ForNodes(s, [&](std::size_t i, const double* x) {
      double a[Grid::kMaxDims];
      h_.PartialMaxMagnitudes(x, box_lo_, box_hi_, a);
      double r = 0.0;
      for (int d = 0; d < dims_; ++d) {
        amax[d] = std::max(amax[d], a[d]);
        r += a[d] / grid_.spacing(d);
        if (local) alpha_node_[d][i] = a[d];
      }
      rate = std::max(rate, r);
    });
    for (int d = 0; d < dims_; ++d) node_stats_[s].hi[d] = amax[d];
    node_stats_[s].rate = rate;
  });
  fixed_local_rate_ = 0.0;
  for (int d = 0; d < dims_; ++d) alpha_global_[d] = 0.0;
  for (std::size_t s = 0; s < node_slabs_; ++s) {
    fixed_local_rate_ = std::max(fixed_local_rate_, node_stats_[s].rate);
    for (int d = 0; d < dims_; ++d) alpha_global_[d] = std::max(alpha_global_[d], node_stats_[s].hi[d]);
  }
}

void LaxFriedrichsRhs::FillCache() {
  const std::size_t entry = static_cast<std::size_t>(cache_size_);
  if (cache_by_last_coordinate_) {
    cache_.resize(row_length_ * entry);
    for (std::size_t i = 0; i < row_length_; ++i) {
      const Grid::Point x = grid_.NodeCoordinates(i);
      h_.FillNodeCache(x.data(), cache_.data() + i * entry);
    }
    return;
  }
  cache_.resize(grid_.size() * entry);
  pool_.Run(node_slabs_, [this, entry](std::size_t s, int) {
    ForNodes(s, [&](std::size_t i, const double* x) { h_.FillNodeCache(x, cache_.data() + i * entry); });
  });
}

template <typename F>
void LaxFriedrichsRhs::ForNodes(std::size_t s, F&& f) {
  const std::size_t begin = s * kNodesPerSlab, end = std::min(grid_.size(), begin + kNodesPerSlab);
  Grid::Index idx = grid_.MultiIndex(begin);
  double x[Grid::kMaxDims] = {};
  for (int d = 0; d < dims_; ++d) x[d] = coordinates_[d][static_cast<std::size_t>(idx[static_cast<std::size_t>(d)])];
  for (std::size_t i = begin; i < end; ++i) {
    f(i, x);
    Advance(last_, &idx, x);
  }
}

void LaxFriedrichsRhs::Advance(int top, Grid::Index* idx, double* x) const {
  for (int d = top; d >= 0; --d) {
    const std::size_t k = static_cast<std::size_t>(d);
    if (++(*idx)[k] < grid_.nodes(d)) {
      x[d] = coordinates_[d][static_cast<std::size_t>((*idx)[k])];
      return;
    }
    (*idx)[k] = 0;
    x[d] = coordinates_[d][0];
  }
}

template <typename F>
void LaxFriedrichsRhs::ForRows(std::size_t s, F&& f) {
  const std::size_t begin = s * rows_per_slab_, end = std::min(rows_, begin + rows_per_slab_);
  Grid::Index idx = grid_.MultiIndex(begin * row_length_);
  double x[Grid::kMaxDims] = {};
  for (int d = 0; d < dims_; ++d) x[d] = coordinates_[d][static_cast<std::size_t>(idx[static_cast<std::size_t>(d)])];
  for (std::size_t row = begin; row < end; ++row) {
    f(row * row_length_, idx, x);
    Advance(last_ - 1, &idx, x);
  }
}

void LaxFriedrichsRhs::RowDerivatives(std::size_t base, const Grid::Index& idx, RowScratch* s, double* const* dminus,
                                      double* const* dplus) const {
  const SpatialScheme scheme = options_.spatial;
  const int g = GhostCells(scheme);
  const int n = static_cast<int>(row_length_);
  const double* row = v_ + base;
  const double* lines[2 * 3 + 1];
  for (int d = 0; d < last_; ++d) {
    StencilLines(grid_.axis(d).boundary, row, grid_.stride(d), idx[static_cast<std::size_t>(d)], grid_.nodes(d), g,
                 n, s->ghost_lines.data(), lines);
    DerivativesAcrossLines(scheme, lines, n, grid_.spacing(d), dminus[d], dplus[d]);
  }
  PadLine(grid_.axis(last_).boundary, row, n, g, s->padded.data());
  LineDerivatives(scheme, s->padded.data(), n, grid_.spacing(last_), s->line_differences.data(), dminus[last_],
                  dplus[last_]);
}

void LaxFriedrichsRhs::RowFlux(std::size_t base, const double* x, RowScratch* s, const double* const* dminus,
                               const double* const* dplus, SlabStats* stats) const {
  const std::size_t n = row_length_;
  const double* alpha[Grid::kMaxDims];
  std::size_t alpha_stride = 1;
  if (options_.dissipation == Dissipation::kGlobal) {
    for (int d = 0; d < dims_; ++d) alpha[d] = &alpha_global_[d];
    alpha_stride = 0;
  } else if (fixed_alpha_) {
    for (int d = 0; d < dims_; ++d) alpha[d] = alpha_node_[d].data() + base;
  } else {
    // Local α from the node's own gradient box [min(D⁻, D⁺), max(D⁻, D⁺)].
    double node[Grid::kMaxDims], lo[Grid::kMaxDims], hi[Grid::kMaxDims], a[Grid::kMaxDims];
    for (int d = 0; d < last_; ++d) node[d] = x[d];
    for (std::size_t k = 0; k < n; ++k) {
      node[last_] = coordinates_[last_][k];
      for (int d = 0; d < dims_; ++d) {
        lo[d] = std::min(dminus[d][k], dplus[d][k]);
        hi[d] = std::max(dminus[d][k], dplus[d][k]);
      }
      h_.PartialMaxMagnitudes(node, lo, hi, a);
      double r = 0.0;
      for (int d = 0; d < dims_; ++d) {
        s->alpha[static_cast<std::size_t>(d) * n + k] = a[d];
        r += a[d] / grid_.spacing(d);
      }
      stats->rate = std::max(stats->rate, r);
    }
    for (int d = 0; d < dims_; ++d) alpha[d] = s->alpha.data() + static_cast<std::size_t>(d) * n;
  }
  double* average[Grid::kMaxDims];
  for (int d = 0; d < dims_; ++d) average[d] = s->average.data() + static_cast<std::size_t>(d) * n;
  RowGradientAndDissipation(dims_, n, dminus, dplus, alpha, alpha_stride, average, s->dissipation.data());
  const double* cache = nullptr;
  if (cache_size_ > 0) cache = cache_.data() + (cache_by_last_coordinate_ ? 0 : base * static_cast<std::size_t>(cache_size_));
  h_.EvaluateLine(x, coordinates_[last_].data(), static_cast<int>(n), average, cache, s->hamiltonian.data());

  stats->finite = RowRate(n, s->hamiltonian.data(), s->dissipation.data(), out_ + base) && stats->finite;
}

void LaxFriedrichsRhs::RateJob(std::size_t slab, int t) {
  RowScratch* s = &scratch_[static_cast<std::size_t>(t)];
  SlabStats& stats = row_stats_[slab];
  stats.rate = 0.0;
  stats.finite = true;
  ForRows(slab, [&](std::size_t base, const Grid::Index& idx, const double* x) {
    double* dminus[Grid::kMaxDims];
    double* dplus[Grid::kMaxDims];
    for (int d = 0; d < dims_; ++d) {
      if (two_pass_) {
        dminus[d] = dm_[d].data() + base;
        dplus[d] = dp_[d].data() + base;
      } else {
        dminus[d] = s->derivatives.data() + 2 * static_cast<std::size_t>(d) * row_length_;
        dplus[d] = dminus[d] + row_length_;
      }
    }
    if (!two_pass_) RowDerivatives(base, idx, s, dminus, dplus);
    RowFlux(base, x, s, dminus, dplus, &stats);
  });
}

void LaxFriedrichsRhs::DerivativeJob(std::size_t slab, int t) {
  RowScratch* s = &scratch_[static_cast<std::size_t>(t)];
  SlabStats& stats = row_stats_[slab];
  for (int d = 0; d < dims_; ++d) {
    stats.lo[d] = std::numeric_limits<double>::infinity();
    stats.hi[d] = -std::numeric_limits<double>::infinity();
  }
  ForRows(slab, [&](std::size_t base, const Grid::Index& idx, const double*) {
    double* dminus[Grid::kMaxDims];
    double* dplus[Grid::kMaxDims];
    for (int d = 0; d < dims_; ++d) {
      dminus[d] = dm_[d].data() + base;
      dplus[d] = dp_[d].data() + base;
    }
    RowDerivatives(base, idx, s, dminus, dplus);
    for (int d = 0; d < dims_; ++d) {
      for (std::size_t k = 0; k < row_length_; ++k) {
        stats.lo[d] = std::min(stats.lo[d], std::min(dminus[d][k], dplus[d][k]));
        stats.hi[d] = std::max(stats.hi[d], std::max(dminus[d][k], dplus[d][k]));
      }
    }
  });
}

void LaxFriedrichsRhs::AlphaJob(std::size_t s) {
  double amax[Grid::kMaxDims] = {};
  ForNodes(s, [&](std::size_t, const double* x) {
    double a[Grid::kMaxDims];
    h_.PartialMaxMagnitudes(x, box_lo_, box_hi_, a);
    for (int d = 0; d < dims_; ++d) amax[d] = std::max(amax[d], a[d]);
  });
  for (int d = 0; d < dims_; ++d) node_stats_[s].hi[d] = amax[d];
}

}  // namespace pkbarrier::levelset::detail
