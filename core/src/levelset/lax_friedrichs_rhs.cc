#include "lax_friedrichs_rhs.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pkbarrier/levelset/derivatives.h"
#include "pkbarrier/levelset/simd_clones.h"

namespace pkbarrier::levelset::detail {
namespace {

// One dimension's part of RowGradientAndDissipation over n nodes: avg[k] = (D⁻ + D⁺)/2 and
// dissipation[k] += α (D⁺ − D⁻)/2 (for the first dimension, kFirst: dissipation[k] = 0 + …,
// the same rounding as a zeroed sum), with α = alpha[k], or alpha[0] for every node when
// kOneAlpha (global dissipation). Separate restrict pointers and unit strides, so that GCC
// vectorises the loop without alias checks or a gather; the same operations in the same
// order as the strided form it replaces (bit-identical).
template <bool kOneAlpha, bool kFirst>
[[gnu::always_inline]] inline void GradientAndDissipationTerm(std::size_t n, const double* __restrict m,
                                                              const double* __restrict p,
                                                              const double* __restrict alpha,
                                                              double* __restrict avg,
                                                              double* __restrict dissipation) {
  const double one_alpha = alpha[0];
  for (std::size_t k = 0; k < n; ++k) {
    avg[k] = 0.5 * (m[k] + p[k]);
    const double term = (kOneAlpha ? one_alpha : alpha[k]) * 0.5 * (p[k] - m[k]);
    dissipation[k] = (kFirst ? 0.0 : dissipation[k]) + term;
  }
}

// GradientAndDissipationTerm for one dimension, its variant picked by one_alpha and first.
PKB_LEVELSET_SIMD_CLONES
void GradientAndDissipation(bool one_alpha, bool first, std::size_t n, const double* __restrict m,
                            const double* __restrict p, const double* __restrict alpha, double* __restrict avg,
                            double* __restrict dissipation) {
  if (one_alpha && first) {
    GradientAndDissipationTerm<true, true>(n, m, p, alpha, avg, dissipation);
  } else if (one_alpha) {
    GradientAndDissipationTerm<true, false>(n, m, p, alpha, avg, dissipation);
  } else if (first) {
    GradientAndDissipationTerm<false, true>(n, m, p, alpha, avg, dissipation);
  } else {
    GradientAndDissipationTerm<false, false>(n, m, p, alpha, avg, dissipation);
  }
}

// For n nodes (a block): average[d][k] = (D⁻_d + D⁺_d)/2 (the gradient H is evaluated at)
// and dissipation[k] = Σ_d α_d (D⁺_d − D⁻_d)/2, summed in d order from 0 (as LaxFriedrichs
// does); alpha_stride 0 repeats one α_d for every node (global dissipation), 1 reads α_d per
// node.
void RowGradientAndDissipation(int dims, std::size_t n, const double* const* dminus, const double* const* dplus,
                               const double* const* alpha, std::size_t alpha_stride, double* const* average,
                               double* dissipation) {
  for (int d = 0; d < dims; ++d) {
    GradientAndDissipation(alpha_stride == 0, d == 0, n, dminus[d], dplus[d], alpha[d], average[d], dissipation);
  }
}

// ∂V/∂τ = min(0, H + dissipation) into out; returns false if any H + dissipation is not
// finite (std::min would hide a NaN).
// (An int count of the non-finite, not a bool AND: GCC vectorises that reduction.)
PKB_LEVELSET_SIMD_CLONES
bool RowRate(std::size_t n, const double* __restrict hamiltonian, const double* __restrict dissipation,
             double* __restrict out) {
  constexpr double kLargest = std::numeric_limits<double>::max();
  int non_finite = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double flux = hamiltonian[k] + dissipation[k];
    non_finite += !(std::abs(flux) <= kLargest);  // ±inf and NaN
    out[k] = flux < 0.0 ? flux : 0.0;
  }
  return non_finite == 0;
}

}  // namespace

BlockScratch::BlockScratch(const Grid& grid, int ghosts, std::size_t block_rows, bool derivative_blocks) {
  const int dims = grid.dims();
  n = static_cast<std::size_t>(grid.nodes(dims - 1));
  const std::size_t g = static_cast<std::size_t>(ghosts), block = block_rows * n;
  padded.resize(block_rows * (n + 2 * g));
  line_differences.resize(3 * block_rows * (n + 2 * g));
  run_differences.resize((block_rows + 2 * g + 1) * n);
  run_lines.resize(block_rows + 2 * g);
  ghost_lines.resize(2 * g * block);
  if (derivative_blocks) derivatives.resize(2 * static_cast<std::size_t>(dims) * block);
  average.resize(static_cast<std::size_t>(dims) * block);
  alpha.resize(static_cast<std::size_t>(dims) * block);
  hamiltonian.resize(block);
  dissipation.resize(block);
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
  const std::size_t run_nodes = static_cast<std::size_t>(run_nodes_);
  block_rows_ = std::min(run_nodes, std::max<std::size_t>(1, kNodesPerSlab / row_length_));
  blocks_per_run_ = (run_nodes + block_rows_ - 1) / block_rows_;
  row_slabs_ = n / row_length_ / run_nodes * blocks_per_run_;
  node_slabs_ = (n + kNodesPerSlab - 1) / kNodesPerSlab;
  row_stats_.resize(row_slabs_);
  node_stats_.resize(node_slabs_);
  for (int t = 0; t < threads; ++t) scratch_.emplace_back(grid, GhostCells(options.spatial), block_rows_, !two_pass_);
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

LaxFriedrichsRhs::Block LaxFriedrichsRhs::BlockOf(std::size_t s) const {
  const std::size_t run = s / blocks_per_run_, first = (s % blocks_per_run_) * block_rows_;
  Block b;
  b.base = (run * static_cast<std::size_t>(run_nodes_) + first) * row_length_;
  b.rows = static_cast<int>(std::min(block_rows_, static_cast<std::size_t>(run_nodes_) - first));
  b.idx = grid_.MultiIndex(b.base);
  for (int d = 0; d < Grid::kMaxDims; ++d) b.x[d] = 0.0;
  for (int d = 0; d < dims_; ++d) b.x[d] = coordinates_[d][static_cast<std::size_t>(b.idx[static_cast<std::size_t>(d)])];
  return b;
}

void LaxFriedrichsRhs::BlockDerivatives(const Block& b, BlockScratch* s, double* const* dminus,
                                        double* const* dplus) const {
  const SpatialScheme scheme = options_.spatial;
  const int g = GhostCells(scheme);
  const int n = static_cast<int>(row_length_), block = b.rows * n;
  const double* values = v_ + b.base;
  // The dimensions before the run's: the whole block side by side, across blocks.
  const double* lines[2 * 3 + 1];
  for (int d = 0; d < run_dim_; ++d) {
    StencilLines(grid_.axis(d).boundary, values, grid_.stride(d), b.idx[static_cast<std::size_t>(d)], grid_.nodes(d),
                 g, block, s->ghost_lines.data(), lines);
    DerivativesAcrossLines(scheme, lines, block, grid_.spacing(d), dminus[d], dplus[d]);
  }
  // The run's dimension: across the block's rows.
  if (run_dim_ >= 0) {
    StencilLineRun(grid_.axis(run_dim_).boundary, values, grid_.stride(run_dim_),
                   b.idx[static_cast<std::size_t>(run_dim_)], b.rows, run_nodes_, g, n, s->ghost_lines.data(),
                   s->run_lines.data());
    DerivativesAcrossLineRun(scheme, s->run_lines.data(), b.rows, n, grid_.spacing(run_dim_),
                             s->run_differences.data(), dminus[run_dim_], dplus[run_dim_]);
  }
  // The last dimension: along each row, the block's rows padded back to back.
  const std::size_t padded_row = row_length_ + 2 * static_cast<std::size_t>(g);
  for (int r = 0; r < b.rows; ++r) {
    PadLine(grid_.axis(last_).boundary, values + static_cast<std::size_t>(r) * row_length_, n, g,
            s->padded.data() + static_cast<std::size_t>(r) * padded_row);
  }
  PaddedLinesDerivatives(scheme, s->padded.data(), b.rows, n, grid_.spacing(last_), s->line_differences.data(),
                         dminus[last_], dplus[last_]);
}

void LaxFriedrichsRhs::BlockFlux(const Block& b, BlockScratch* s, const double* const* dminus,
                                 const double* const* dplus, SlabStats* stats) const {
  const std::size_t n = row_length_, block = static_cast<std::size_t>(b.rows) * n;
  // Row r's coordinates: the block's, the run's dimension at its r-th node.
  double x[Grid::kMaxDims];
  const auto row_coordinates = [&](int r) {
    for (int d = 0; d < Grid::kMaxDims; ++d) x[d] = b.x[d];
    if (run_dim_ >= 0) {
      x[run_dim_] = coordinates_[run_dim_][static_cast<std::size_t>(b.idx[static_cast<std::size_t>(run_dim_)] + r)];
    }
  };
  const double* alpha[Grid::kMaxDims];
  std::size_t alpha_stride = 1;
  if (options_.dissipation == Dissipation::kGlobal) {
    for (int d = 0; d < dims_; ++d) alpha[d] = &alpha_global_[d];
    alpha_stride = 0;
  } else if (fixed_alpha_) {
    for (int d = 0; d < dims_; ++d) alpha[d] = alpha_node_[d].data() + b.base;
  } else {
    // Local α from the node's own gradient box [min(D⁻, D⁺), max(D⁻, D⁺)].
    double node[Grid::kMaxDims], lo[Grid::kMaxDims], hi[Grid::kMaxDims], a[Grid::kMaxDims];
    for (int r = 0; r < b.rows; ++r) {
      row_coordinates(r);
      for (int d = 0; d < last_; ++d) node[d] = x[d];
      for (std::size_t k = 0; k < n; ++k) {
        const std::size_t i = static_cast<std::size_t>(r) * n + k;
        node[last_] = coordinates_[last_][k];
        for (int d = 0; d < dims_; ++d) {
          lo[d] = std::min(dminus[d][i], dplus[d][i]);
          hi[d] = std::max(dminus[d][i], dplus[d][i]);
        }
        h_.PartialMaxMagnitudes(node, lo, hi, a);
        double rate = 0.0;
        for (int d = 0; d < dims_; ++d) {
          s->alpha[static_cast<std::size_t>(d) * block + i] = a[d];
          rate += a[d] / grid_.spacing(d);
        }
        stats->rate = std::max(stats->rate, rate);
      }
    }
    for (int d = 0; d < dims_; ++d) alpha[d] = s->alpha.data() + static_cast<std::size_t>(d) * block;
  }
  double* average[Grid::kMaxDims];
  for (int d = 0; d < dims_; ++d) average[d] = s->average.data() + static_cast<std::size_t>(d) * block;
  RowGradientAndDissipation(dims_, block, dminus, dplus, alpha, alpha_stride, average, s->dissipation.data());
  // H over the block's rows at once (EvaluateLines: rows that differ in the run's coordinate
  // only; EvaluateLine's unit, one line along the last dimension, in 1-D).
  const std::size_t entry = static_cast<std::size_t>(cache_size_);
  const double* cache = nullptr;
  if (cache_size_ > 0) cache = cache_.data() + (cache_by_last_coordinate_ ? 0 : b.base * entry);
  const std::size_t cache_stride = cache_by_last_coordinate_ ? 0 : n * entry;
  if (run_dim_ >= 0) {
    h_.EvaluateLines(b.x, run_dim_,
                     coordinates_[run_dim_].data() + b.idx[static_cast<std::size_t>(run_dim_)], b.rows,
                     coordinates_[last_].data(), static_cast<int>(n), average, cache, cache_stride,
                     s->hamiltonian.data());
  } else {
    h_.EvaluateLine(b.x, coordinates_[last_].data(), static_cast<int>(n), average, cache, s->hamiltonian.data());
  }
  stats->finite = RowRate(block, s->hamiltonian.data(), s->dissipation.data(), out_ + b.base) && stats->finite;
}

void LaxFriedrichsRhs::RateJob(std::size_t slab, int t) {
  BlockScratch* s = &scratch_[static_cast<std::size_t>(t)];
  SlabStats& stats = row_stats_[slab];
  stats.rate = 0.0;
  stats.finite = true;
  const Block b = BlockOf(slab);
  const std::size_t block = static_cast<std::size_t>(b.rows) * row_length_;
  double* dminus[Grid::kMaxDims];
  double* dplus[Grid::kMaxDims];
  for (int d = 0; d < dims_; ++d) {
    if (two_pass_) {
      dminus[d] = dm_[d].data() + b.base;
      dplus[d] = dp_[d].data() + b.base;
    } else {
      dminus[d] = s->derivatives.data() + 2 * static_cast<std::size_t>(d) * block;
      dplus[d] = dminus[d] + block;
    }
  }
  if (!two_pass_) BlockDerivatives(b, s, dminus, dplus);
  BlockFlux(b, s, dminus, dplus, &stats);
}

void LaxFriedrichsRhs::DerivativeJob(std::size_t slab, int t) {
  BlockScratch* s = &scratch_[static_cast<std::size_t>(t)];
  SlabStats& stats = row_stats_[slab];
  const Block b = BlockOf(slab);
  const std::size_t block = static_cast<std::size_t>(b.rows) * row_length_;
  double* dminus[Grid::kMaxDims];
  double* dplus[Grid::kMaxDims];
  for (int d = 0; d < dims_; ++d) {
    dminus[d] = dm_[d].data() + b.base;
    dplus[d] = dp_[d].data() + b.base;
  }
  BlockDerivatives(b, s, dminus, dplus);
  for (int d = 0; d < dims_; ++d) {
    stats.lo[d] = std::numeric_limits<double>::infinity();
    stats.hi[d] = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < block; ++k) {
      stats.lo[d] = std::min(stats.lo[d], std::min(dminus[d][k], dplus[d][k]));
      stats.hi[d] = std::max(stats.hi[d], std::max(dminus[d][k], dplus[d][k]));
    }
  }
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
