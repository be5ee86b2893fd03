// One-sided (upwind) approximations of ∂V/∂x_d at every node (issue 4), for the
// Lax–Friedrichs numerical Hamiltonian. Each scheme returns the left-biased D⁻ and the
// right-biased D⁺ (Osher & Fedkiw, "Level Set Methods and Dynamic Implicit Surfaces", 2003,
// §3.2–3.4; ToolboxLS upwindFirst*.m):
//   kUpwind1: D⁻ = (φ_i − φ_{i−1})/h, D⁺ = (φ_{i+1} − φ_i)/h              order 1, 1 ghost
//   kEno2:    Newton divided differences, the smoother of two stencils    order 2, 2 ghosts
//   kEno3:    the smoothest of three 4-point stencils                      order 3, 3 ghosts
//   kWeno5:   Jiang & Peng (SIAM J. Sci. Comput. 21, 2000) weighting of the three ENO3
//             candidates, smoothness indicators as Jiang & Shu, ε = kWeno5Epsilon
//             (constant, in squared derivative units), ideal weights 0.1, 0.6, 0.3   order 5
// Exactness: upwind1 on linear, ENO2 on quadratic, ENO3 and WENO5 on cubic φ (every
// candidate stencil interpolates a cubic exactly, so any convex combination does too).
//
// Boundaries are ghost cells (a boundary condition is a pad function, as in hj_reachability):
//   periodic:    φ_{−k} = φ_{n−k}, φ_{n−1+k} = φ_{k−1}
//   extrapolate: linear extrapolation of the two edge nodes,
//                φ_{−k} = φ_0 + k (φ_0 − φ_1), φ_{n−1+k} = φ_{n−1} + k (φ_{n−1} − φ_{n−2})
//                (plain linear, not ToolboxLS's "away from zero" variant).
//
// Two ways to run a scheme, with the same operations in the same order (bit-identical):
//   - along a line (LineDerivatives; PaddedLinesDerivatives for several): the line's values
//     copied into a padded buffer; for the contiguous (last) dimension, and for
//     DerivativesAlongLines on any dimension;
//   - across lines (DerivativesAcrossLines): n neighbouring nodes at once, side by side,
//     from the 2g+1 lines at index offsets −g..g along the dimension (StencilLines), so the
//     inner loops run over the contiguous dimension whatever the dimension differentiated:
//     the solver's path for every dimension but the last (no gather, no full-grid arrays).
// WENO5 along a line computes each centre's three smoothness indicators once for the D⁻ of
// one node and the D⁺ of the node before it; across lines so does a run of consecutive lines
// (DerivativesAcrossLineRun), while a single line's nodes compute both.
// The hot kernels are compiled for several instruction sets (simd_clones.h).
//
// Units: derivatives are value units per unit of the dimension's coordinate.
// Thread-safety: free functions without shared state; each caller passes its own scratch.
#ifndef PKBARRIER_LEVELSET_DERIVATIVES_H_
#define PKBARRIER_LEVELSET_DERIVATIVES_H_

#include <cstddef>
#include <string>
#include <vector>

#include "pkbarrier/levelset/grid.h"

namespace pkbarrier::levelset {

enum class SpatialScheme { kUpwind1, kEno2, kEno3, kWeno5 };
const char* SpatialSchemeToString(SpatialScheme scheme);  // "upwind1", "eno2", "eno3", "weno5"
// Returns false (and leaves *scheme unchanged) for an unknown name.
bool StringToSpatialScheme(const std::string& name, SpatialScheme* scheme);

// Jiang & Peng's ε in the WENO5 weights α_k = w_k/(ε + S_k)².
constexpr double kWeno5Epsilon = 1e-6;

// Ghost cells each side that `scheme` reads: 1, 2, 3, 3. Also its formal order: 1, 2, 3, 5
// (SchemeOrder).
int GhostCells(SpatialScheme scheme);
int SchemeOrder(SpatialScheme scheme);

// Copies line[0..n) into padded[g..g+n) and fills g ghost cells each side per `boundary`
// (see the header comment). padded has n + 2g entries. Requires n ≥ 2 (throws otherwise).
void PadLine(BoundaryKind boundary, const double* line, int n, int g, double* padded);

// D⁻ and D⁺ at the n interior nodes of a padded line (n + 2·GhostCells(scheme) entries,
// interior at [g, g+n)), node spacing h. `differences` is scratch of ≥ 3(n + 2g) entries.
void LineDerivatives(SpatialScheme scheme, const double* padded, int n, double h,
                     double* differences, double* dminus, double* dplus);
// LineDerivatives for `count` padded lines back to back (line j at padded + j(n + 2g)), into
// dminus/dplus + j·n; bit-identical to LineDerivatives line by line. WENO5 runs its loops
// over all the lines at once (faster for short lines). `differences`: ≥ 3·count·(n + 2g).
void PaddedLinesDerivatives(SpatialScheme scheme, const double* padded, int count, int n, double h,
                            double* differences, double* dminus, double* dplus);

// The 2g+1 lines of a stencil across lines: `line` points to n contiguous values at index
// `index` (0 ≤ index < nodes) of a dimension whose flat step is `stride` (its lines at other
// indices lie at line + (j − index)·stride). Sets lines[k], k = 0..2g, to the values at index
// index − g + k: inside the grid a pointer into it, beyond the edge the ghost line per
// `boundary` (the wrapped line if periodic; if extrapolated, φ_0 + k (φ_0 − φ_1) etc. as
// PadLine, written into `ghosts`, scratch of ≥ 2g·n entries). Requires nodes ≥ 2.
void StencilLines(BoundaryKind boundary, const double* line, std::size_t stride, int index, int nodes, int g,
                  int n, double* ghosts, const double** lines);
// The same for a run of `count` consecutive indices index..index+count−1 (index + count ≤
// nodes): lines[k], k = 0..count+2g−1, holds the values at index index − g + k. StencilLines
// is the run of one.
void StencilLineRun(BoundaryKind boundary, const double* line, std::size_t stride, int index, int count, int nodes,
                    int g, int n, double* ghosts, const double** lines);

// D⁻ and D⁺ along one dimension at n nodes side by side: lines[k] (k = 0..2g, g =
// GhostCells(scheme)) holds each node's neighbour at index offset k − g along it (from
// StencilLines), node spacing h. Equals LineDerivatives node by node, bit for bit.
void DerivativesAcrossLines(SpatialScheme scheme, const double* const* lines, int n, double h, double* dminus,
                            double* dplus);
// DerivativesAcrossLines for each of `count` consecutive lines of a run (lines from
// StencilLineRun: line j's stencil is lines[j..j+2g]), into dminus/dplus + j·n. WENO5 shares
// each centre's smoothness indicators between the D⁻ of one line and the D⁺ of the line
// before it, as LineDerivatives does along a line: about half the indicator work of line-by-
// line. Bit-identical to DerivativesAcrossLines line by line. `differences` is scratch of
// ≥ (count + 2g + 1)·n entries.
void DerivativesAcrossLineRun(SpatialScheme scheme, const double* const* lines, int count, int n, double h,
                              double* differences, double* dminus, double* dplus);

// Per-thread scratch for DerivativesAlongLines; sized once for a grid (no allocation after).
struct LineScratch {
  explicit LineScratch(const Grid& grid);
  std::vector<double> line, padded, differences, dminus, dplus;
};

// Number of grid lines along dimension d (size()/nodes(d)).
std::size_t LineCount(const Grid& grid, int d);

// D⁻, D⁺ along dimension d for lines [first_line, last_line) (line ℓ: the nodes whose other
// indices decode from ℓ in row-major order), written into dminus/dplus (size() entries, flat
// order). Lines are independent: disjoint line ranges may run concurrently with separate
// scratch. Values are read from `values` (size() entries).
void DerivativesAlongLines(const Grid& grid, SpatialScheme scheme, int d, const double* values,
                           std::size_t first_line, std::size_t last_line, double* dminus,
                           double* dplus, LineScratch* scratch);

// Convenience: all lines of dimension d, serial. Resizes the outputs to grid.size().
void UpwindDerivatives(const Grid& grid, SpatialScheme scheme, int d, const std::vector<double>& values,
                       std::vector<double>* dminus, std::vector<double>* dplus);

}  // namespace pkbarrier::levelset

#endif  // PKBARRIER_LEVELSET_DERIVATIVES_H_
