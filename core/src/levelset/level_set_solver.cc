#include "pkbarrier/levelset/level_set_solver.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <thread>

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

struct LineSlab {
  int dim;
  std::size_t first, last;
};

// Per-slab reduction record (fixed size; combined in slab order).
struct SlabStats {
  double lo[Grid::kMaxDims];
  double hi[Grid::kMaxDims];
  double rate = 0.0;
  bool finite = true;
};

// All state of one solve; allocated in the constructor, reused by every stage.
class Solver {
 public:
  Solver(const Grid& grid, const Hamiltonian& h, const LevelSetOptions& options, int threads)
      : grid_(grid), h_(h), options_(options), dims_(grid.dims()), pool_(threads) {
    const std::size_t n = grid.size();
    for (int d = 0; d < dims_; ++d) {
      dm_[d].resize(n);
      dp_[d].resize(n);
      coordinates_[d].resize(static_cast<std::size_t>(grid.nodes(d)));
      for (int i = 0; i < grid.nodes(d); ++i) coordinates_[d][static_cast<std::size_t>(i)] = grid.Coordinate(d, i);
      const std::size_t lines = LineCount(grid, d);
      const std::size_t per = std::max<std::size_t>(1, kNodesPerSlab / static_cast<std::size_t>(grid.nodes(d)));
      for (std::size_t first = 0; first < lines; first += per) {
        line_slabs_.push_back({d, first, std::min(lines, first + per)});
      }
    }
    node_slabs_ = (n + kNodesPerSlab - 1) / kNodesPerSlab;
    line_stats_.resize(line_slabs_.size());
    node_stats_.resize(node_slabs_);
    for (int t = 0; t < threads; ++t) scratch_.emplace_back(grid);
    line_job_ = [this](std::size_t s, int t) { LineJob(s, t); };
    alpha_job_ = [this](std::size_t s, int) { AlphaJob(s); };
    rhs_job_ = [this](std::size_t s, int) { RhsJob(s); };
    if (fixed_alpha_) PrecomputeAlpha();
    if (cache_size_ > 0) {
      cache_.resize(grid.size() * static_cast<std::size_t>(cache_size_));
      pool_.Run(node_slabs_, [this](std::size_t s, int) {
        ForNodes(s, [&](std::size_t i, const double* x) {
          h_.FillNodeCache(x, cache_.data() + i * static_cast<std::size_t>(cache_size_));
        });
      });
    }
  }

  // dV/dτ at v into out; returns max Σ α_i/Δx_i (NaN if anything was non-finite).
  double Rhs(const double* v, double* out) {
    v_ = v;
    out_ = out;
    pool_.Run(line_slabs_.size(), line_job_);
    if (options_.dissipation == Dissipation::kGlobal && !fixed_alpha_) {
      for (int d = 0; d < dims_; ++d) {
        box_lo_[d] = std::numeric_limits<double>::infinity();
        box_hi_[d] = -std::numeric_limits<double>::infinity();
      }
      for (std::size_t s = 0; s < line_slabs_.size(); ++s) {
        const int d = line_slabs_[s].dim;
        box_lo_[d] = std::min(box_lo_[d], line_stats_[s].lo[d]);
        box_hi_[d] = std::max(box_hi_[d], line_stats_[s].hi[d]);
      }
      pool_.Run(node_slabs_, alpha_job_);
      for (int d = 0; d < dims_; ++d) alpha_global_[d] = 0.0;
      for (std::size_t s = 0; s < node_slabs_; ++s) {
        for (int d = 0; d < dims_; ++d) alpha_global_[d] = std::max(alpha_global_[d], node_stats_[s].hi[d]);
      }
    }
    pool_.Run(node_slabs_, rhs_job_);
    double rate = 0.0;
    bool finite = true;
    for (std::size_t s = 0; s < node_slabs_; ++s) {
      rate = std::max(rate, node_stats_[s].rate);
      finite = finite && node_stats_[s].finite;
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

  void LineJob(std::size_t s, int t) {
    const LineSlab& slab = line_slabs_[s];
    const int d = slab.dim;
    DerivativesAlongLines(grid_, options_.spatial, d, v_, slab.first, slab.last, dm_[d].data(), dp_[d].data(),
                          &scratch_[static_cast<std::size_t>(t)]);
    if (options_.dissipation != Dissipation::kGlobal || fixed_alpha_) return;
    // The slab's range of derivatives, for the global gradient box.
    const std::size_t n = static_cast<std::size_t>(grid_.nodes(d)), stride = grid_.stride(d);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t line = slab.first; line < slab.last; ++line) {
      const std::size_t base = (line / stride) * stride * n + line % stride;
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t at = base + i * stride;
        lo = std::min(lo, std::min(dm_[d][at], dp_[d][at]));
        hi = std::max(hi, std::max(dm_[d][at], dp_[d][at]));
      }
    }
    line_stats_[s].lo[d] = lo;
    line_stats_[s].hi[d] = hi;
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
      for (int d = dims_ - 1; d >= 0; --d) {
        const std::size_t k = static_cast<std::size_t>(d);
        if (++idx[k] < grid_.nodes(d)) {
          x[d] = coordinates_[d][static_cast<std::size_t>(idx[k])];
          break;
        }
        idx[k] = 0;
        x[d] = coordinates_[d][0];
      }
    }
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

  void RhsJob(std::size_t s) {
    const bool local = options_.dissipation == Dissipation::kLocal;
    double rate = 0.0;
    bool finite = true;
    ForNodes(s, [&](std::size_t i, const double* x) {
      double m[Grid::kMaxDims], p[Grid::kMaxDims], lo[Grid::kMaxDims], hi[Grid::kMaxDims], a[Grid::kMaxDims];
      for (int d = 0; d < dims_; ++d) {
        m[d] = dm_[d][i];
        p[d] = dp_[d][i];
      }
      const double* alpha = alpha_global_;
      if (local && fixed_alpha_) {
        for (int d = 0; d < dims_; ++d) a[d] = alpha_node_[d][i];
        alpha = a;
      } else if (local) {
        for (int d = 0; d < dims_; ++d) {
          lo[d] = std::min(m[d], p[d]);
          hi[d] = std::max(m[d], p[d]);
        }
        h_.PartialMaxMagnitudes(x, lo, hi, a);
        double r = 0.0;
        for (int d = 0; d < dims_; ++d) r += a[d] / grid_.spacing(d);
        rate = std::max(rate, r);
        alpha = a;
      }
      // ∂V/∂τ = min(0, −Ĥ_{−H}) = min(0, H(x, p̄) + Σ α_i (D⁺_i − D⁻_i)/2) (see the header;
      // LaxFriedrichs(h, x, m, p, alpha, −1) negated, written out to use the node cache).
      double avg[Grid::kMaxDims];
      double diss = 0.0;
      for (int d = 0; d < dims_; ++d) {
        avg[d] = 0.5 * (m[d] + p[d]);
        diss += alpha[d] * 0.5 * (p[d] - m[d]);
      }
      const double hv = cache_size_ > 0
                            ? h_.EvaluateCached(x, cache_.data() + i * static_cast<std::size_t>(cache_size_), avg)
                            : h_.Evaluate(x, avg);
      const double flux = hv + diss;
      finite = finite && std::isfinite(flux);  // std::min would hide a NaN
      out_[i] = flux < 0.0 ? flux : 0.0;
    });
    node_stats_[s].rate = rate;
    node_stats_[s].finite = finite;
  }

  const Grid& grid_;
  const Hamiltonian& h_;
  const LevelSetOptions& options_;
  const int dims_;
  const bool fixed_alpha_ = h_.DissipationIndependentOfGradient();
  double fixed_local_rate_ = 0.0;
  const int cache_size_ = h_.NodeCacheSize();
  std::vector<double> cache_;  // cache_size_ doubles per node (Hamiltonian::FillNodeCache)
  std::vector<double> alpha_node_[Grid::kMaxDims];
  SlabPool pool_;
  std::vector<double> dm_[Grid::kMaxDims], dp_[Grid::kMaxDims], coordinates_[Grid::kMaxDims];
  std::vector<LineSlab> line_slabs_;
  std::size_t node_slabs_ = 0;
  std::vector<SlabStats> line_stats_, node_stats_;
  std::vector<LineScratch> scratch_;
  SlabPool::Job line_job_, alpha_job_, rhs_job_;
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
    const double dt = rate > 0.0 ? options.cfl / rate : left;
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
