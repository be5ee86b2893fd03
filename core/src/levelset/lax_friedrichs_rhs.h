// Private to core: the right-hand side of the level-set solver's method of lines
// (level_set_solver.h, "Evaluation of the right-hand side"): dV/dτ = min(0, −Ĥ_{−H}) with the
// Lax–Friedrichs flux, evaluated one row at a time over fixed slabs, and the CFL rate
// max_x Σ_i α_i(x)/Δx_i the time step is taken from.
//
// The work unit (a slab) is a block: consecutive rows (a row is the n nodes of a line along
// the last dimension, contiguous in memory) along the second-to-last dimension, at most
// kNodesPerSlab nodes, all other indices fixed, so the block too is contiguous. For each
// block the D⁻, D⁺ of every dimension are computed into per-thread block buffers: the last
// dimension along each row; the second-to-last across the block's rows as one run
// (DerivativesAcrossLineRun: WENO5's indicators shared between neighbouring rows); the
// others across blocks, the whole block side by side from the 2g+1 blocks around it. Then
// at once the Lax–Friedrichs rate row by row: one pass over the grid per stage, no
// full-grid derivative arrays. Global dissipation with a gradient-dependent α needs the
// derivative box of the whole grid before any flux; only then the derivatives go to
// full-grid arrays in a first pass and the rate follows in a second.
//
// Ownership and thread-safety: a LaxFriedrichsRhs is one solve's workspace, allocated in the
// constructor and reused by every stage; it borrows `grid`, `h` and `options` (they must
// outlive it) and owns its SlabPool. Rhs and MaxAbsDifference are called from one thread (the
// solve's); they spread the slabs over the pool's threads, and per-slab reductions are
// combined in slab order, so results do not depend on the thread count.
#ifndef PKBARRIER_CORE_SRC_LEVELSET_LAX_FRIEDRICHS_RHS_H_
#define PKBARRIER_CORE_SRC_LEVELSET_LAX_FRIEDRICHS_RHS_H_

#include <cstddef>
#include <vector>

#include "pkbarrier/levelset/grid.h"
#include "pkbarrier/levelset/hamiltonian.h"
#include "pkbarrier/levelset/level_set_solver.h"
#include "pkbarrier/levelset/slab_pool.h"

namespace pkbarrier::levelset::detail {

// Nodes per slab of the parallel loops (rows are grouped into slabs of about as many nodes).
inline constexpr std::size_t kNodesPerSlab = 4096;

// Per-slab reduction record (fixed size; combined in slab order).
struct SlabStats {
  double lo[Grid::kMaxDims];
  double hi[Grid::kMaxDims];
  double rate = 0.0;
  bool finite = true;
};

// Per-thread scratch for one block of up to block_rows rows (a row: a grid line along the
// last, contiguous dimension, n = nodes(last) nodes); sized once, reused by every block.
struct BlockScratch {
  BlockScratch(const Grid& grid, int ghosts, std::size_t block_rows, bool derivative_blocks);
  std::size_t n;
  std::vector<double> padded, line_differences;  // the last dimension (PaddedLinesDerivatives), the rows
  std::vector<double> run_differences;            // the second-to-last (DerivativesAcrossLineRun)
  std::vector<const double*> run_lines;           // its rows −g..count−1+g (StencilLineRun)
  std::vector<double> ghost_lines;                // ghost rows or blocks (StencilLines, StencilLineRun)
  std::vector<double> derivatives;                // D⁻_d at 2d·B, D⁺_d at (2d+1)·B, B = block nodes (fused pass)
  std::vector<double> average, alpha;             // (D⁻ + D⁺)/2 and local α, d at d·B
  std::vector<double> hamiltonian, dissipation;   // H(x, p̄) and Σ_d α_d (D⁺_d − D⁻_d)/2
};

class LaxFriedrichsRhs {
 public:
  // `threads` ≥ 1 workers for the slabs.
  LaxFriedrichsRhs(const Grid& grid, const Hamiltonian& h, const LevelSetOptions& options, int threads);

  // dV/dτ at v into out (grid.size() entries each); returns max Σ α_i/Δx_i (NaN if anything
  // was non-finite).
  double Rhs(const double* v, double* out);

  // max |a − b| over all nodes, reduced over fixed slabs.
  double MaxAbsDifference(const double* a, const double* b);

 private:
  // α(x) once per node (the Hamiltonian says it ignores the gradient box): the global maxima,
  // and for local dissipation the per-node values and the CFL rate max Σ α_i/Δx_i.
  void PrecomputeAlpha();
  // The Hamiltonian's node cache: one entry per node, or, if it depends on the last
  // coordinate only, per node of the first row (the same for every row).
  void FillCache();
  // Walks the nodes of node slab s with their coordinates (an odometer over the indices).
  template <typename F>
  void ForNodes(std::size_t s, F&& f);
  // Steps the multi-index idx (and its coordinates x) by one in row-major order over the
  // dimensions 0..top.
  void Advance(int top, Grid::Index* idx, double* x) const;
  // The block of slab s: its first flat index, its first row's indices and coordinates (the
  // last dimension's at 0) and its number of rows.
  struct Block {
    std::size_t base;
    Grid::Index idx;
    double x[Grid::kMaxDims];
    int rows;
  };
  Block BlockOf(std::size_t s) const;
  // D⁻_d, D⁺_d (d < dims) at the nodes of block b into dminus[d], dplus[d] (b.rows ·
  // row_length_ entries each).
  void BlockDerivatives(const Block& b, BlockScratch* s, double* const* dminus, double* const* dplus) const;
  // ∂V/∂τ = min(0, −Ĥ_{−H}) = min(0, H(x, p̄) + Σ α_i (D⁺_i − D⁻_i)/2) at the nodes of block b
  // (see level_set_solver.h; LaxFriedrichs(h, x, m, p, alpha, −1) negated, written out to use
  // EvaluateLines over the block's rows and the node cache) from its derivatives. Updates the
  // slab's rate and finiteness.
  void BlockFlux(const Block& b, BlockScratch* s, const double* const* dminus, const double* const* dplus,
                 SlabStats* stats) const;
  // The fused pass (derivatives of the block into scratch, then its rate), or with two_pass_
  // the second pass (the rate from the full-grid derivative arrays).
  void RateJob(std::size_t slab, int t);
  // two_pass_'s first pass: the derivatives into dm_, dp_ and the slab's derivative box.
  void DerivativeJob(std::size_t slab, int t);
  // two_pass_: the maxima of α over node slab s for the grid's derivative box.
  void AlphaJob(std::size_t s);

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
  // Blocks run along the second-to-last dimension (none in 1-D: a block is the one row).
  const int run_dim_ = dims_ - 2;
  const int run_nodes_ = run_dim_ >= 0 ? grid_.nodes(run_dim_) : 1;
  std::size_t block_rows_ = 0, blocks_per_run_ = 0, row_slabs_ = 0, node_slabs_ = 0;
  std::vector<SlabStats> row_stats_, node_stats_;
  std::vector<BlockScratch> scratch_;
  SlabPool::Job rate_job_, derivative_job_, alpha_job_;
  const double* v_ = nullptr;
  double* out_ = nullptr;
  const double* diff_a_ = nullptr;
  const double* diff_b_ = nullptr;
  double box_lo_[Grid::kMaxDims] = {}, box_hi_[Grid::kMaxDims] = {}, alpha_global_[Grid::kMaxDims] = {};
};

}  // namespace pkbarrier::levelset::detail

#endif  // PKBARRIER_CORE_SRC_LEVELSET_LAX_FRIEDRICHS_RHS_H_
