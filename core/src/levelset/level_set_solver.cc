#include "pkbarrier/levelset/level_set_solver.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "pkbarrier/levelset/simd_clones.h"
#include "pkbarrier/levelset/slab_pool.h"

namespace pkbarrier::levelset {

const char* ConvergenceCriterionToString(ConvergenceCriterion c) {
  switch (c) {
    case ConvergenceCriterion::kNone: return "none";
    case ConvergenceCriterion::kValueChange: return "value_change";
    case ConvergenceCriterion::kZeroLevelSet: return "zero_level_set";
  }
  return "unknown";
}

bool StringToConvergenceCriterion(const std::string& name, ConvergenceCriterion* c) {
  for (ConvergenceCriterion v : {ConvergenceCriterion::kNone, ConvergenceCriterion::kValueChange,
                                 ConvergenceCriterion::kZeroLevelSet}) {
    if (name == ConvergenceCriterionToString(v)) {
      *c = v;
      return true;
    }
  }
  return false;
}

const char* TerminationToString(Termination t) {
  switch (t) {
    case Termination::kHorizon: return "horizon";
    case Termination::kConverged: return "converged";
    case Termination::kCancelled: return "cancelled";
    case Termination::kCflFailure: return "cfl_failure";
  }
  return "unknown";
}

bool StringToTermination(const std::string& name, Termination* t) {
  for (Termination v : {Termination::kHorizon, Termination::kConverged, Termination::kCancelled,
                        Termination::kCflFailure}) {
    if (name == TerminationToString(v)) {
      *t = v;
      return true;
    }
  }
  return false;
}

bool LevelSetOptions::IsValid(std::string* error) const {
  std::ostringstream os;
  if (!(cfl > 0.0 && cfl <= 1.0)) {
    os << "cfl must be in (0, 1] (cfl = " << cfl << ")";
  } else if (!(std::isfinite(horizon) && horizon > 0.0)) {
    os << "horizon must be finite and > 0 (horizon = " << horizon << ")";
  } else if (!(std::isfinite(convergence_window) && convergence_window > 0.0)) {
    os << "convergence_window must be finite and > 0 (convergence_window = " << convergence_window << ")";
  } else if (!(convergence_tolerance >= 0.0)) {
    os << "convergence_tolerance must be >= 0 (convergence_tolerance = " << convergence_tolerance << ")";
  } else if (threads < 0) {
    os << "threads must be >= 0 (threads = " << threads << ")";
  } else if (max_steps < 1) {
    os << "max_steps must be >= 1 (max_steps = " << max_steps << ")";
  } else if (!(std::isfinite(max_step) && max_step >= 0.0)) {
    os << "max_step must be finite and >= 0 (max_step = " << max_step << ")";
  } else {
    return true;
  }
  if (error != nullptr) *error = os.str();
  return false;
}

std::size_t CountNonPositive(const std::vector<double>& values) {
  return static_cast<std::size_t>(std::count_if(values.begin(), values.end(), [](double v) { return v <= 0.0; }));
}

namespace {

constexpr std::size_t kNodesPerSlab = 4096;

// Per-slab reduction record (fixed size; combined in slab order).
struct SlabStats {
  double lo[Grid::kMaxDims];
  double hi[Grid::kMaxDims];
  double rate = 0.0;
  bool finite = true;
};

// Per-thread scratch for one row (a grid line along the last, contiguous dimension, n =
// nodes(last) nodes); sized once, reused by every row.
struct RowScratch {
  RowScratch(const Grid& grid, int ghosts, bool derivative_rows) {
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
  std::size_t n;
  std::vector<double> padded, line_differences;  // the last dimension (LineDerivatives)
  std::vector<double> ghost_lines;                // the others (StencilLines' ghost rows)
  std::vector<double> derivatives;                // D⁻_d at 2d·n, D⁺_d at (2d+1)·n (fused pass)
  std::vector<double> average, alpha;             // (D⁻ + D⁺)/2 and local α, d at d·n
  std::vector<double> hamiltonian, dissipation;   // H(x, p̄) and Σ_d α_d (D⁺_d − D⁻_d)/2
};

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

// All state of one solve; allocated in the constructor, reused by every stage.
//
// The work unit is a row: the n nodes of a line along the last dimension, contiguous in
// memory. For each row the D⁻, D⁺ of every dimension are computed into per-thread row
// buffers (the last dimension along the row, the others across rows from the 2g+1 rows
// around it), then at once the Lax–Friedrichs rate: one pass over the grid per stage, no
// full-grid derivative arrays. Global dissipation with a gradient-dependent α needs the
// derivative box of the whole grid before any flux; only then the derivatives go to
// full-grid arrays in a first pass and the rate follows in a second.
class Solver {
 public:
  Solver(const Grid& grid, const Hamiltonian& h, const LevelSetOptions& options, int threads)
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

  // dV/dτ at v into out; returns max Σ α_i/Δx_i (NaN if anything was non-finite).
  double Rhs(const double* v, double* out) {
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

  // max |a − b| over all nodes, reduced over fixed slabs.
  double MaxAbsDifference(const double* a, const double* b) {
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

 private:
  // α(x) once per node (the Hamiltonian says it ignores the gradient box): the global maxima,
  // and for local dissipation the per-node values and the CFL rate max Σ α_i/Δx_i.
  void PrecomputeAlpha() {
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

  // The Hamiltonian's node cache: one entry per node, or, if it depends on the last
  // coordinate only, per node of the first row (the same for every row).
  void FillCache() {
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

  // Walks the nodes of node slab s with their coordinates (an odometer over the indices).
  template <typename F>
  void ForNodes(std::size_t s, F&& f) {
    const std::size_t begin = s * kNodesPerSlab, end = std::min(grid_.size(), begin + kNodesPerSlab);
    Grid::Index idx = grid_.MultiIndex(begin);
    double x[Grid::kMaxDims] = {};
    for (int d = 0; d < dims_; ++d) x[d] = coordinates_[d][static_cast<std::size_t>(idx[static_cast<std::size_t>(d)])];
    for (std::size_t i = begin; i < end; ++i) {
      f(i, x);
      Advance(last_, &idx, x);
    }
  }

  // Steps the multi-index idx (and its coordinates x) by one in row-major order over the
  // dimensions 0..top.
  void Advance(int top, Grid::Index* idx, double* x) const {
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

  // Walks the rows of row slab s: f(first flat index of the row, indices, coordinates), the
  // last dimension's index and coordinate left at 0 and its first node.
  template <typename F>
  void ForRows(std::size_t s, F&& f) {
    const std::size_t begin = s * rows_per_slab_, end = std::min(rows_, begin + rows_per_slab_);
    Grid::Index idx = grid_.MultiIndex(begin * row_length_);
    double x[Grid::kMaxDims] = {};
    for (int d = 0; d < dims_; ++d) x[d] = coordinates_[d][static_cast<std::size_t>(idx[static_cast<std::size_t>(d)])];
    for (std::size_t row = begin; row < end; ++row) {
      f(row * row_length_, idx, x);
      Advance(last_ - 1, &idx, x);
    }
  }

  // D⁻_d, D⁺_d (d < dims) at the row starting at flat index `base` into dminus[d], dplus[d]
  // (row_length_ entries each).
  void RowDerivatives(std::size_t base, const Grid::Index& idx, RowScratch* s, double* const* dminus,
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

  // ∂V/∂τ = min(0, −Ĥ_{−H}) = min(0, H(x, p̄) + Σ α_i (D⁺_i − D⁻_i)/2) at the row starting
  // at `base` (see the header; LaxFriedrichs(h, x, m, p, alpha, −1) negated, written out per
  // row to use EvaluateLine and the node cache). Updates the slab's rate and finiteness.
  void RowFlux(std::size_t base, const double* x, RowScratch* s, const double* const* dminus,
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

  // The fused pass (derivatives of the row into scratch, then its rate), or with two_pass_
  // the second pass (the rate from the full-grid derivative arrays).
  void RateJob(std::size_t slab, int t) {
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

  // two_pass_'s first pass: the derivatives into dm_, dp_ and the slab's derivative box.
  void DerivativeJob(std::size_t slab, int t) {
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

  void AlphaJob(std::size_t s) {
    double amax[Grid::kMaxDims] = {};
    ForNodes(s, [&](std::size_t, const double* x) {
      double a[Grid::kMaxDims];
      h_.PartialMaxMagnitudes(x, box_lo_, box_hi_, a);
      for (int d = 0; d < dims_; ++d) amax[d] = std::max(amax[d], a[d]);
    });
    for (int d = 0; d < dims_; ++d) node_stats_[s].hi[d] = amax[d];
  }

  const Grid& grid_;
  const Hamiltonian& h_;
  const LevelSetOptions& options_;
  const int dims_, last_;
  const std::size_t row_length_;  // nodes of the last dimension: a row
  const bool fixed_alpha_ = h_.DissipationIndependentOfGradient();
  const bool two_pass_ = options_.dissipation == Dissipation::kGlobal && !fixed_alpha_;
  double fixed_local_rate_ = 0.0;
  const int cache_size_ = h_.NodeCacheSize();
  const bool cache_by_last_coordinate_ = h_.NodeCacheDependsOnLastCoordinateOnly();
  std::vector<double> cache_;  // cache_size_ doubles per node or per last-dimension node
  std::vector<double> alpha_node_[Grid::kMaxDims];
  SlabPool pool_;
  std::vector<double> dm_[Grid::kMaxDims], dp_[Grid::kMaxDims];  // two_pass_ only
  std::vector<double> coordinates_[Grid::kMaxDims];
  std::size_t rows_ = 0, rows_per_slab_ = 0, row_slabs_ = 0, node_slabs_ = 0;
  std::vector<SlabStats> row_stats_, node_stats_;
  std::vector<RowScratch> scratch_;
  SlabPool::Job rate_job_, derivative_job_, alpha_job_;
  const double* v_ = nullptr;
  double* out_ = nullptr;
  const double* diff_a_ = nullptr;
  const double* diff_b_ = nullptr;
  double box_lo_[Grid::kMaxDims] = {}, box_hi_[Grid::kMaxDims] = {}, alpha_global_[Grid::kMaxDims] = {};
};

}  // namespace

LevelSetSummary SolveReachableTube(const Grid& grid, const Hamiltonian& hamiltonian, const LevelSetOptions& options,
                                   const RunContext& context, std::vector<double>* values) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("LevelSetOptions: " + error);
  if (hamiltonian.dims() != grid.dims()) {
    throw std::invalid_argument("SolveReachableTube: hamiltonian.dims() = " + std::to_string(hamiltonian.dims()) +
                                " != grid.dims() = " + std::to_string(grid.dims()));
  }
  if (values == nullptr || values->size() != grid.size()) {
    throw std::invalid_argument("SolveReachableTube: values must have grid.size() = " + std::to_string(grid.size()) +
                                " entries");
  }
  for (int d = 0; d < grid.dims(); ++d) {
    if (grid.nodes(d) < GhostCells(options.spatial) + 1) {
      throw std::invalid_argument("SolveReachableTube: dimension " + std::to_string(d) + " has " +
                                  std::to_string(grid.nodes(d)) + " nodes; " +
                                  SpatialSchemeToString(options.spatial) + " needs >= " +
                                  std::to_string(GhostCells(options.spatial) + 1));
    }
  }
  int threads = options.threads;
  if (threads == 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

  Solver solver(grid, hamiltonian, options, threads);
  TvdRungeKutta rk(options.time, grid.size());
  std::vector<double> snapshot;
  const bool check = options.convergence != ConvergenceCriterion::kNone;
  if (check) snapshot = *values;

  LevelSetSummary summary;
  double t = 0.0, window_start = 0.0;
  const double horizon = options.horizon;
  bool last = false;
  const TvdRungeKutta::Rhs rhs = [&solver](const double* v, double* out) { return solver.Rhs(v, out); };
  const TvdRungeKutta::StepSize step_size = [&](double rate) {
    if (!std::isfinite(rate)) return std::numeric_limits<double>::quiet_NaN();
    const double left = horizon - t;
    double dt = rate > 0.0 ? options.cfl / rate : left;
    if (options.max_step > 0.0) dt = std::min(dt, options.max_step);
    last = dt >= left;
    return last ? left : dt;
  };
  double* v = values->data();

  while (t < horizon) {
    if (context.Cancelled()) {
      summary.status = Status::kCancelled;
      summary.termination = Termination::kCancelled;
      summary.message = "cancelled at tau = " + std::to_string(t) + " after " + std::to_string(summary.steps) +
                        " steps";
      summary.t_reached = t;
      return summary;
    }
    if (summary.steps >= options.max_steps) {
      summary.status = Status::kSolverFailure;
      summary.termination = Termination::kCflFailure;
      summary.message = "max_steps = " + std::to_string(options.max_steps) + " reached at tau = " +
                        std::to_string(t) + " (the time step collapsed)";
      summary.t_reached = t;
      return summary;
    }
    const double dt = rk.Step(rhs, step_size, v);
    if (!std::isfinite(dt) || dt <= 0.0) {  // a non-finite flux makes the rate NaN (Solver::Rhs)
      summary.status = Status::kSolverFailure;
      summary.termination = Termination::kCflFailure;
      summary.message = "non-finite rate or value at step " + std::to_string(summary.steps + 1) + ", tau = " +
                        std::to_string(t);
      summary.t_reached = t;
      return summary;
    }
    t = last ? horizon : t + dt;
    ++summary.steps;
    context.Progress(std::min(1.0, t / horizon));

    if (check && t - window_start >= options.convergence_window * (1.0 - 1e-12)) {
      bool converged = false;
      if (options.convergence == ConvergenceCriterion::kValueChange) {
        converged = solver.MaxAbsDifference(v, snapshot.data()) <= options.convergence_tolerance * (t - window_start);
      } else {
        converged = true;
        for (std::size_t i = 0; i < snapshot.size() && converged; ++i) {
          converged = (v[i] <= 0.0) == (snapshot[i] <= 0.0);
        }
      }
      if (converged) {
        summary.converged = true;
        summary.converged_at = t;
        if (t < horizon) {
          summary.termination = Termination::kConverged;
          summary.t_reached = t;
          summary.message = std::string("converged (") + ConvergenceCriterionToString(options.convergence) +
                            ") at tau = " + std::to_string(t) + " after " + std::to_string(summary.steps) + " steps";
          return summary;
        }
      }
      std::copy(v, v + snapshot.size(), snapshot.begin());
      window_start = t;
    }
  }
  summary.t_reached = t;
  summary.message = "reached the horizon tau = " + std::to_string(t) + " in " + std::to_string(summary.steps) +
                    " steps" + (summary.converged ? " (converged)" : "");
  return summary;
}

}  // namespace pkbarrier::levelset
