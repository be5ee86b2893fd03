#include "pkbarrier/levelset/derivatives.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>

#include "pkbarrier/levelset/simd_clones.h"

namespace pkbarrier::levelset {

const char* SpatialSchemeToString(SpatialScheme scheme) {
  switch (scheme) {
    case SpatialScheme::kUpwind1: return "upwind1";
    case SpatialScheme::kEno2: return "eno2";
    case SpatialScheme::kEno3: return "eno3";
    case SpatialScheme::kWeno5: return "weno5";
  }
  return "unknown";
}

bool StringToSpatialScheme(const std::string& name, SpatialScheme* scheme) {
  for (SpatialScheme s : {SpatialScheme::kUpwind1, SpatialScheme::kEno2, SpatialScheme::kEno3,
                          SpatialScheme::kWeno5}) {
    if (name == SpatialSchemeToString(s)) {
      *scheme = s;
      return true;
    }
  }
  return false;
}

int GhostCells(SpatialScheme scheme) {
  switch (scheme) {
    case SpatialScheme::kUpwind1: return 1;
    case SpatialScheme::kEno2: return 2;
    case SpatialScheme::kEno3: return 3;
    case SpatialScheme::kWeno5: return 3;
  }
  return 3;
}

int SchemeOrder(SpatialScheme scheme) {
  switch (scheme) {
    case SpatialScheme::kUpwind1: return 1;
    case SpatialScheme::kEno2: return 2;
    case SpatialScheme::kEno3: return 3;
    case SpatialScheme::kWeno5: return 5;
  }
  return 1;
}

void PadLine(BoundaryKind boundary, const double* line, int n, int g, double* padded) {
  if (n < 2) throw std::invalid_argument("PadLine: n must be >= 2 (n = " + std::to_string(n) + ")");
  std::copy(line, line + n, padded + g);
  if (boundary == BoundaryKind::kPeriodic) {
    for (int k = 1; k <= g; ++k) {
      padded[g - k] = line[((n - k) % n + n) % n];
      padded[g + n - 1 + k] = line[(k - 1) % n];
    }
  } else {
    const double left_slope = line[0] - line[1];
    const double right_slope = line[n - 1] - line[n - 2];
    for (int k = 1; k <= g; ++k) {
      padded[g - k] = line[0] + k * left_slope;
      padded[g + n - 1 + k] = line[n - 1] + k * right_slope;
    }
  }
}

namespace {

// The per-node formulas, shared by the along- and across-line paths. u(m) is the first
// difference Δ_{i+m} = (φ_{i+m+1} − φ_{i+m})/h around node i, m = −g..g−1.

// ENO2 (kThird = false) or ENO3 at node i from Newton divided differences, starting from
// Δ_{i−1} for D⁻ (kMinus) or Δ_i for D⁺: D²_m = (Δ_m − Δ_{m−1})/(2h); the smaller |D²| picks
// the stencil's second point (left: start k−1, right: k), then the smaller third difference
// (D²_{s+1} − D²_s)/(3h) the third; the terms are q += c·(2(i−k) − 1)·h and
// q += c₃·(3r² − 6r + 2)·h² with r = i − (stencil start) (Osher & Fedkiw §3.3). Written
// with selects rather than indices so that the node loops vectorise.
template <bool kThird, bool kMinus, typename Differences>
inline double Eno(const Differences& u, double h) {
  constexpr int k = kMinus ? -1 : 0;
  auto d2 = [&u, h](int m) { return (u(m) - u(m - 1)) / (2.0 * h); };
  const double a = d2(k), b = d2(k + 1);
  const bool left = std::abs(a) <= std::abs(b);
  double q = u(k);
  q += (left ? a : b) * (kMinus ? 1.0 : -1.0) * h;  // 2(i − k) − 1 = ±1
  if (kThird) {
    const double third_left = (a - d2(k - 1)) / (3.0 * h);
    const double third_mid = (b - a) / (3.0 * h);
    const double third_right = (d2(k + 2) - b) / (3.0 * h);
    const double a3 = left ? third_left : third_mid, b3 = left ? third_mid : third_right;
    const double c3 = std::abs(a3) <= std::abs(b3) ? a3 : b3;
    // 3r² − 6r + 2 for r = i − start ∈ {0, 1, 2}: 2, −1, 2; r = 1 for D⁻ right, D⁺ left.
    const bool r_is_one = kMinus ? !left : left;
    q += c3 * (r_is_one ? -1.0 : 2.0) * h * h;
  }
  return q;
}

// Jiang–Peng WENO5 (Osher & Fedkiw eq. 3.28–3.39) on the five differences u0..u4 around a
// centre. D⁻ at node i reads Δ_{i−3..i+1}; D⁺ at node i reads Δ_{i−2..i+2} reversed, so the
// smoothness indicators S_k of a centre serve the D⁻ of one node and the D⁺ of the node
// before it (reversal maps S1 ↔ S3). The weights c_k/(ε + S_k)² are normalised after
// multiplying through by Π_k (ε + S_k)²: one division instead of four (equal up to
// rounding; no under/overflow for S_k ≲ 1e70); Weno5Smoothness holds those products.
struct Weno5Smoothness {
  double q12, q13, q23;  // (ε + S_a)²(ε + S_b)² for the pairs of indicators
};

inline Weno5Smoothness Weno5Indicators(double u0, double u1, double u2, double u3, double u4) {
  constexpr double k13_12 = 13.0 / 12.0;
  const double a1 = u0 - 2.0 * u1 + u2, b1 = u0 - 4.0 * u1 + 3.0 * u2;
  const double a2 = u1 - 2.0 * u2 + u3, b2 = u1 - u3;
  const double a3 = u2 - 2.0 * u3 + u4, b3 = 3.0 * u2 - 4.0 * u3 + u4;
  const double e1 = kWeno5Epsilon + k13_12 * a1 * a1 + 0.25 * b1 * b1;
  const double e2 = kWeno5Epsilon + k13_12 * a2 * a2 + 0.25 * b2 * b2;
  const double e3 = kWeno5Epsilon + k13_12 * a3 * a3 + 0.25 * b3 * b3;
  const double q1 = e1 * e1, q2 = e2 * e2, q3 = e3 * e3;
  return {q1 * q2, q1 * q3, q2 * q3};
}

// Left-biased: v1..v5 = u0..u4, ideal weights 0.1, 0.6, 0.3 on S1, S2, S3.
inline double Weno5Minus(double u0, double u1, double u2, double u3, double u4, const Weno5Smoothness& s) {
  constexpr double kSixth = 1.0 / 6.0;
  const double p1 = (2.0 * u0 - 7.0 * u1 + 11.0 * u2) * kSixth;
  const double p2 = (-u1 + 5.0 * u2 + 2.0 * u3) * kSixth;
  const double p3 = (2.0 * u2 + 5.0 * u3 - u4) * kSixth;
  const double w1 = 0.1 * s.q23, w2 = 0.6 * s.q13, w3 = 0.3 * s.q12;
  return (w1 * p1 + w2 * p2 + w3 * p3) / (w1 + w2 + w3);
}

// Right-biased: v1..v5 = u4..u0, whose indicators are S3, S2, S1 (the left-biased formula
// on the reversed differences, with S1 and S3 swapped).
inline double Weno5Plus(double u0, double u1, double u2, double u3, double u4, const Weno5Smoothness& s) {
  return Weno5Minus(u4, u3, u2, u1, u0, Weno5Smoothness{s.q23, s.q13, s.q12});
}

// D⁻, D⁺ at nodes i = 0..n−1 from the values vm3[i] = φ_{i−3}, vm2[i] = φ_{i−2}, …,
// vp3[i] = φ_{i+3} (those beyond the scheme's width g are not read), via the first
// differences Δ_{i+m} = (φ_{i+m+1} − φ_{i+m})·(1/h) formed in registers. WENO5 computes both
// centres' indicators at every node (the along-line path shares them: Weno5ByCentre).
// Separate restrict pointers, so that GCC vectorises the loop without alias checks.
template <SpatialScheme kScheme>
[[gnu::always_inline]] inline void NodeDerivatives(int n, double h, const double* __restrict vm3,
                                                   const double* __restrict vm2, const double* __restrict vm1,
                                                   const double* __restrict v0, const double* __restrict vp1,
                                                   const double* __restrict vp2, const double* __restrict vp3,
                                                   double* __restrict dminus, double* __restrict dplus) {
  constexpr bool kWide = kScheme == SpatialScheme::kEno3 || kScheme == SpatialScheme::kWeno5;  // g = 3
  constexpr bool kUpwind = kScheme == SpatialScheme::kUpwind1;                                   // g = 1
  const double inv_h = 1.0 / h;
  for (int i = 0; i < n; ++i) {
    const double f0 = v0[i], fm1 = vm1[i], fp1 = vp1[i];
    const double fm2 = kUpwind ? 0.0 : vm2[i], fp2 = kUpwind ? 0.0 : vp2[i];
    const double fm3 = kWide ? vm3[i] : 0.0, fp3 = kWide ? vp3[i] : 0.0;
    // u[m + 3] = Δ_{i+m}
    const double u[6] = {(fm2 - fm3) * inv_h, (fm1 - fm2) * inv_h, (f0 - fm1) * inv_h,
                         (fp1 - f0) * inv_h,  (fp2 - fp1) * inv_h, (fp3 - fp2) * inv_h};
    const auto at = [&u](int m) { return u[m + 3]; };
    if constexpr (kUpwind) {
      dminus[i] = u[2];
      dplus[i] = u[3];
    } else if constexpr (kScheme == SpatialScheme::kEno2 || kScheme == SpatialScheme::kEno3) {
      constexpr bool kThird = kScheme == SpatialScheme::kEno3;
      dminus[i] = Eno<kThird, true>(at, h);
      dplus[i] = Eno<kThird, false>(at, h);
    } else {
      dminus[i] = Weno5Minus(u[0], u[1], u[2], u[3], u[4], Weno5Indicators(u[0], u[1], u[2], u[3], u[4]));
      dplus[i] = Weno5Plus(u[1], u[2], u[3], u[4], u[5], Weno5Indicators(u[1], u[2], u[3], u[4], u[5]));
    }
  }
}

// NodeDerivatives for `scheme`; values[j + 3] points to φ_{i+j} at node 0 (only j = −g..g are
// read).
PKB_LEVELSET_SIMD_CLONES
void DerivativesFromValues(SpatialScheme scheme, int n, double h, const double* const* values, double* dminus,
                           double* dplus) {
  const double* const* v = values;
  switch (scheme) {
    case SpatialScheme::kUpwind1:
      NodeDerivatives<SpatialScheme::kUpwind1>(n, h, v[0], v[1], v[2], v[3], v[4], v[5], v[6], dminus, dplus);
      break;
    case SpatialScheme::kEno2:
      NodeDerivatives<SpatialScheme::kEno2>(n, h, v[0], v[1], v[2], v[3], v[4], v[5], v[6], dminus, dplus);
      break;
    case SpatialScheme::kEno3:
      NodeDerivatives<SpatialScheme::kEno3>(n, h, v[0], v[1], v[2], v[3], v[4], v[5], v[6], dminus, dplus);
      break;
    case SpatialScheme::kWeno5:
      NodeDerivatives<SpatialScheme::kWeno5>(n, h, v[0], v[1], v[2], v[3], v[4], v[5], v[6], dminus, dplus);
      break;
  }
}

// WENO5 by centre c = 0..centres−1 on the differences dd (u = dd[c..c+4]): the D⁻ of one node
// (fm[c]) and the D⁺ of the node before it (fp[c]) from the centre's indicators.
PKB_LEVELSET_SIMD_CLONES
void Weno5ByCentre(int centres, const double* __restrict dd, double* __restrict fm, double* __restrict fp) {
  for (int c = 0; c < centres; ++c) {
    const double u0 = dd[c], u1 = dd[c + 1], u2 = dd[c + 2], u3 = dd[c + 3], u4 = dd[c + 4];
    const Weno5Smoothness smoothness = Weno5Indicators(u0, u1, u2, u3, u4);
    fm[c] = Weno5Minus(u0, u1, u2, u3, u4, smoothness);
    fp[c] = Weno5Plus(u0, u1, u2, u3, u4, smoothness);
  }
}

// WENO5 by centre across lines: for the n nodes side by side, the centre whose differences
// are the rows u0..u4 gives fm (the D⁻ of one line) and fp (the D⁺ of the line before it).
PKB_LEVELSET_SIMD_CLONES
void Weno5ByCentreAcross(int n, const double* __restrict u0, const double* __restrict u1,
                         const double* __restrict u2, const double* __restrict u3, const double* __restrict u4,
                         double* __restrict fm, double* __restrict fp) {
  for (int k = 0; k < n; ++k) {
    const Weno5Smoothness smoothness = Weno5Indicators(u0[k], u1[k], u2[k], u3[k], u4[k]);
    fm[k] = Weno5Minus(u0[k], u1[k], u2[k], u3[k], u4[k], smoothness);
    fp[k] = Weno5Plus(u0[k], u1[k], u2[k], u3[k], u4[k], smoothness);
  }
}

// First differences between consecutive lines: out[k] = (next[k] − line[k])·(1/h), the Δ of
// NodeDerivatives.
PKB_LEVELSET_SIMD_CLONES
void LineDifferences(int n, double inv_h, const double* __restrict line, const double* __restrict next,
                     double* __restrict out) {
  for (int k = 0; k < n; ++k) out[k] = (next[k] - line[k]) * inv_h;
}

// The ghost lines of one side of an extrapolated edge, `count` (1..3) of them back to back in
// out (line c at out + c·n), line c s_first + c·s_step cells beyond the edge:
// out[c·n + i] = edge[i] + s (edge[i] − inner[i]) (PadLine's formula). One pass reads the edge
// and the inner line once for all of a side's ghosts.
template <int kCount>
[[gnu::always_inline]] inline void ExtrapolatedLinesOf(int n, int s_first, int s_step, const double* __restrict edge,
                                                       const double* __restrict inner, double* __restrict out) {
  double s[kCount];
  for (int c = 0; c < kCount; ++c) s[c] = s_first + c * s_step;
  for (int i = 0; i < n; ++i) {
    const double e = edge[i], slope = e - inner[i];
    for (int c = 0; c < kCount; ++c) out[static_cast<std::size_t>(c) * static_cast<std::size_t>(n) + i] = e + s[c] * slope;
  }
}

PKB_LEVELSET_SIMD_CLONES
void ExtrapolatedLines(int n, int count, int s_first, int s_step, const double* __restrict edge,
                       const double* __restrict inner, double* __restrict out) {
  switch (count) {
    case 1: ExtrapolatedLinesOf<1>(n, s_first, s_step, edge, inner, out); break;
    case 2: ExtrapolatedLinesOf<2>(n, s_first, s_step, edge, inner, out); break;
    default: ExtrapolatedLinesOf<3>(n, s_first, s_step, edge, inner, out); break;
  }
}

}  // namespace

void LineDerivatives(SpatialScheme scheme, const double* padded, int n, double h, double* dd, double* dminus,
                     double* dplus) {
  PaddedLinesDerivatives(scheme, padded, 1, n, h, dd, dminus, dplus);
}

PKB_LEVELSET_SIMD_CLONES
void PaddedLinesDerivatives(SpatialScheme scheme, const double* padded, int count, int n, double h, double* dd,
                            double* dminus, double* dplus) {
  const int g = GhostCells(scheme);
  const int m = n + 2 * g;  // a padded line
  const auto line = [](int j, int width) { return static_cast<std::size_t>(j) * static_cast<std::size_t>(width); };
  if (scheme != SpatialScheme::kWeno5) {
    for (int j = 0; j < count; ++j) {
      // Node i sits at padded index i + g: φ_{i+j} = padded[i + g + j].
      const double* values[7];
      const double* p = padded + line(j, m);
      for (int k = -3; k <= 3; ++k) values[k + 3] = k >= -g && k <= g ? p + g + k : p;
      DerivativesFromValues(scheme, n, h, values, dminus + line(j, n), dplus + line(j, n));
    }
    return;
  }
  // The differences and the centres run over all lines at once, as one long line (one
  // vectorised loop rather than one short loop per line); the centres that straddle two
  // lines are computed and not used. Each difference and centre is the same operations on
  // the same values as for a single line, so the results are bit-identical.
  const double inv_h = 1.0 / h;
  const int total = count * m;
  for (int k = 0; k + 1 < total; ++k) dd[k] = (padded[k + 1] - padded[k]) * inv_h;
  // Centre c of line j (padded indexing, u = Δ_{c−2..c+2}) = g − 1 + k, k = 0..n: D⁻ of node k
  // and D⁺ of node k − 1; over all lines, centre j·m + k.
  double* fm = dd + total;  // D⁻ by centre
  double* fp = fm + total;  // D⁺ by centre
  Weno5ByCentre((count - 1) * m + n + 1, dd + (g - 3), fm, fp);
  for (int j = 0; j < count; ++j) {
    const double* line_fm = fm + line(j, m);
    const double* line_fp = fp + line(j, m);
    double* line_dminus = dminus + line(j, n);
    double* line_dplus = dplus + line(j, n);
    for (int i = 0; i < n; ++i) {
      line_dminus[i] = line_fm[i];
      line_dplus[i] = line_fp[i + 1];
    }
  }
}

void StencilLines(BoundaryKind boundary, const double* line, std::size_t stride, int index, int nodes, int g,
                  int n, double* ghosts, const double** lines) {
  StencilLineRun(boundary, line, stride, index, 1, nodes, g, n, ghosts, lines);
}

void StencilLineRun(BoundaryKind boundary, const double* line, std::size_t stride, int index, int count, int nodes,
                    int g, int n, double* ghosts, const double** lines) {
  if (nodes < 2) throw std::invalid_argument("StencilLines: nodes must be >= 2 (nodes = " + std::to_string(nodes) + ")");
  if (count < 1 || index < 0 || index + count > nodes) {
    throw std::invalid_argument("StencilLineRun: the run " + std::to_string(index) + " + " + std::to_string(count) +
                                " is outside the " + std::to_string(nodes) + " nodes");
  }
  const auto at = [line, stride, index](int j) {
    return line + (static_cast<std::ptrdiff_t>(j) - index) * static_cast<std::ptrdiff_t>(stride);
  };
  // Ghost slots 0..g−1 below the edge, g..2g−1 above it; a side's ghosts are consecutive slots.
  int below = 0, above = 0;  // the ghosts on each side
  for (int k = 0; k < count + 2 * g; ++k) {
    const int j = index - g + k;
    if (j >= 0 && j < nodes) {
      lines[k] = at(j);
    } else if (boundary == BoundaryKind::kPeriodic) {
      lines[k] = at((j % nodes + nodes) % nodes);
    } else {
      const int slot = j < 0 ? k : k - count;
      lines[k] = ghosts + static_cast<std::ptrdiff_t>(slot) * n;
      ++(j < 0 ? below : above);
    }
  }
  // PadLine's φ_{−s} = φ_0 + s (φ_0 − φ_1) and φ_{n−1+s} = φ_{n−1} + s (φ_{n−1} − φ_{n−2}):
  // below, slots 0.. hold s = g − index, g − index − 1, …; above, slots g.. hold s = 1, 2, ….
  if (below > 0) ExtrapolatedLines(n, below, g - index, -1, at(0), at(1), ghosts);
  if (above > 0) {
    const int first_slot = nodes - index + g - count;  // k = nodes − index + g: j = nodes
    ExtrapolatedLines(n, above, 1, 1, at(nodes - 1), at(nodes - 2), ghosts + static_cast<std::ptrdiff_t>(first_slot) * n);
  }
}

void DerivativesAcrossLines(SpatialScheme scheme, const double* const* lines, int n, double h, double* dminus,
                            double* dplus) {
  const int g = GhostCells(scheme);
  const double* values[7];  // values[j + 3]: φ at offset j
  for (int j = -3; j <= 3; ++j) values[j + 3] = j >= -g && j <= g ? lines[j + g] : lines[g];
  DerivativesFromValues(scheme, n, h, values, dminus, dplus);
}

void DerivativesAcrossLineRun(SpatialScheme scheme, const double* const* lines, int count, int n, double h,
                              double* differences, double* dminus, double* dplus) {
  const std::size_t width = static_cast<std::size_t>(n);
  if (scheme != SpatialScheme::kWeno5) {
    for (int j = 0; j < count; ++j) {
      const std::size_t at = static_cast<std::size_t>(j) * width;
      DerivativesAcrossLines(scheme, lines + j, n, h, dminus + at, dplus + at);
    }
    return;
  }
  // Row r of `differences` is Δ between lines r and r + 1 (index offsets −3 + r, −2 + r);
  // centre c = 0..count reads rows c..c+4: the D⁻ of line c and the D⁺ of line c − 1. The two
  // rows after the differences take the D⁺ of line −1 and the D⁻ of line count (not needed).
  const double inv_h = 1.0 / h;
  const int rows = count + 2 * 3 - 1;
  for (int r = 0; r < rows; ++r) {
    LineDifferences(n, inv_h, lines[r], lines[r + 1], differences + static_cast<std::size_t>(r) * width);
  }
  double* unused_minus = differences + static_cast<std::size_t>(rows) * width;
  double* unused_plus = unused_minus + width;
  const auto row = [differences, width](int r) { return differences + static_cast<std::size_t>(r) * width; };
  for (int c = 0; c <= count; ++c) {
    double* fm = c < count ? dminus + static_cast<std::size_t>(c) * width : unused_minus;
    double* fp = c > 0 ? dplus + static_cast<std::size_t>(c - 1) * width : unused_plus;
    Weno5ByCentreAcross(n, row(c), row(c + 1), row(c + 2), row(c + 3), row(c + 4), fm, fp);
  }
}

LineScratch::LineScratch(const Grid& grid) {
  int max_n = 0;
  for (int d = 0; d < grid.dims(); ++d) max_n = std::max(max_n, grid.nodes(d));
  const std::size_t n = static_cast<std::size_t>(max_n);
  const std::size_t padded_n = n + 2 * 3;  // the widest scheme's ghost cells
  line.resize(n);
  padded.resize(padded_n);
  differences.resize(3 * padded_n);
  dminus.resize(n);
  dplus.resize(n);
}

std::size_t LineCount(const Grid& grid, int d) {
  return grid.size() / static_cast<std::size_t>(grid.nodes(d));
}

void DerivativesAlongLines(const Grid& grid, SpatialScheme scheme, int d, const double* values,
                           std::size_t first_line, std::size_t last_line, double* dminus,
                           double* dplus, LineScratch* s) {
  const int n = grid.nodes(d);
  const std::size_t stride = grid.stride(d);
  const std::size_t span = stride * static_cast<std::size_t>(n);
  const int g = GhostCells(scheme);
  const double h = grid.spacing(d);
  const BoundaryKind boundary = grid.axis(d).boundary;
  for (std::size_t line = first_line; line < last_line; ++line) {
    // Row-major: ℓ = outer·stride + inner; the line's first node is outer·span + inner.
    const std::size_t base = (line / stride) * span + line % stride;
    if (stride == 1) {
      PadLine(boundary, values + base, n, g, s->padded.data());
      LineDerivatives(scheme, s->padded.data(), n, h, s->differences.data(), dminus + base, dplus + base);
      continue;
    }
    for (int i = 0; i < n; ++i) s->line[static_cast<std::size_t>(i)] = values[base + static_cast<std::size_t>(i) * stride];
    PadLine(boundary, s->line.data(), n, g, s->padded.data());
    LineDerivatives(scheme, s->padded.data(), n, h, s->differences.data(), s->dminus.data(), s->dplus.data());
    for (int i = 0; i < n; ++i) {
      const std::size_t at = base + static_cast<std::size_t>(i) * stride;
      dminus[at] = s->dminus[static_cast<std::size_t>(i)];
      dplus[at] = s->dplus[static_cast<std::size_t>(i)];
    }
  }
}

void UpwindDerivatives(const Grid& grid, SpatialScheme scheme, int d, const std::vector<double>& values,
                       std::vector<double>* dminus, std::vector<double>* dplus) {
  if (values.size() != grid.size()) throw std::invalid_argument("UpwindDerivatives: values.size() != grid.size()");
  if (d < 0 || d >= grid.dims()) throw std::invalid_argument("UpwindDerivatives: bad dimension " + std::to_string(d));
  dminus->resize(grid.size());
  dplus->resize(grid.size());
  LineScratch scratch(grid);
  DerivativesAlongLines(grid, scheme, d, values.data(), 0, LineCount(grid, d), dminus->data(), dplus->data(),
                        &scratch);
}

}  // namespace pkbarrier::levelset
