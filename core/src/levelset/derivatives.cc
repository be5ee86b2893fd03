#include "pkbarrier/levelset/derivatives.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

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

// ENO of order 2 or 3 at padded index j, starting from the first difference Δ_k (between
// k and k+1); k = j−1 gives D⁻, k = j gives D⁺. dd[m] = Δ_m = (φ_{m+1} − φ_m)/h.
inline double Eno(const double* dd, int j, int k, double h, bool third) {
  auto d2 = [dd, h](int m) { return (dd[m] - dd[m - 1]) / (2.0 * h); };  // D²_m
  double q = dd[k];
  const double a = d2(k), b = d2(k + 1);
  const bool left = std::abs(a) <= std::abs(b);
  const double c = left ? a : b;
  const int ks = left ? k - 1 : k;
  q += c * (2.0 * (j - k) - 1.0) * h;
  if (third) {
    const double a3 = (d2(ks + 1) - d2(ks)) / (3.0 * h);
    const double b3 = (d2(ks + 2) - d2(ks + 1)) / (3.0 * h);
    const double c3 = std::abs(a3) <= std::abs(b3) ? a3 : b3;
    const double r = static_cast<double>(j - ks);
    q += c3 * (3.0 * r * r - 6.0 * r + 2.0) * h * h;
  }
  return q;
}

}  // namespace

void LineDerivatives(SpatialScheme scheme, const double* padded, int n, double h, double* dd,
                     double* dminus, double* dplus) {
  const int g = GhostCells(scheme);
  const int m = n + 2 * g;
  const double inv_h = 1.0 / h;
  for (int k = 0; k + 1 < m; ++k) dd[k] = (padded[k + 1] - padded[k]) * inv_h;
  switch (scheme) {
    case SpatialScheme::kUpwind1:
      for (int i = 0; i < n; ++i) {
        const int j = i + g;
        dminus[i] = dd[j - 1];
        dplus[i] = dd[j];
      }
      break;
    case SpatialScheme::kEno2:
    case SpatialScheme::kEno3: {
      const bool third = scheme == SpatialScheme::kEno3;
      for (int i = 0; i < n; ++i) {
        const int j = i + g;
        dminus[i] = Eno(dd, j, j - 1, h, third);
        dplus[i] = Eno(dd, j, j, h, third);
      }
      break;
    }
    case SpatialScheme::kWeno5: {
      // Jiang–Peng WENO5 (Osher & Fedkiw eq. 3.28–3.39). D⁻ at node i reads the differences
      // u = Δ_{c−2..c+2} around c = i+g−1, D⁺ at node i−1 reads the same five reversed, so the
      // three smoothness indicators S_k of a center serve both (reversal maps S1↔S3).
      // The weights c_k/(ε + S_k)² are normalised after multiplying through by
      // Π_k (ε + S_k)²: one division instead of four (equal up to rounding; no under/overflow
      // for S_k ≲ 1e70).
      constexpr double kSixth = 1.0 / 6.0, k13_12 = 13.0 / 12.0;
      double* fm = dd + m;  // D⁻ by center k = c − (g−1), k = 0..n
      double* fp = fm + m;  // D⁺ by center
      for (int c = g - 1; c <= g + n - 1; ++c) {
        const double u0 = dd[c - 2], u1 = dd[c - 1], u2 = dd[c], u3 = dd[c + 1], u4 = dd[c + 2];
        const double a1 = u0 - 2.0 * u1 + u2, b1 = u0 - 4.0 * u1 + 3.0 * u2;
        const double a2 = u1 - 2.0 * u2 + u3, b2 = u1 - u3;
        const double a3 = u2 - 2.0 * u3 + u4, b3 = 3.0 * u2 - 4.0 * u3 + u4;
        const double e1 = kWeno5Epsilon + k13_12 * a1 * a1 + 0.25 * b1 * b1;
        const double e2 = kWeno5Epsilon + k13_12 * a2 * a2 + 0.25 * b2 * b2;
        const double e3 = kWeno5Epsilon + k13_12 * a3 * a3 + 0.25 * b3 * b3;
        const double q1 = e1 * e1, q2 = e2 * e2, q3 = e3 * e3;
        const double q12 = q1 * q2, q13 = q1 * q3, q23 = q2 * q3;
        // Left-biased: v1..v5 = u0..u4, ideal weights 0.1, 0.6, 0.3 on S1, S2, S3.
        const double pm1 = (2.0 * u0 - 7.0 * u1 + 11.0 * u2) * kSixth;
        const double pm2 = (-u1 + 5.0 * u2 + 2.0 * u3) * kSixth;
        const double pm3 = (2.0 * u2 + 5.0 * u3 - u4) * kSixth;
        const double wm1 = 0.1 * q23, wm2 = 0.6 * q13, wm3 = 0.3 * q12;
        // Right-biased: v1..v5 = u4..u0, whose indicators are S3, S2, S1.
        const double pp1 = (2.0 * u4 - 7.0 * u3 + 11.0 * u2) * kSixth;
        const double pp2 = (-u3 + 5.0 * u2 + 2.0 * u1) * kSixth;
        const double pp3 = (2.0 * u2 + 5.0 * u1 - u0) * kSixth;
        const double wp1 = 0.1 * q12, wp2 = 0.6 * q13, wp3 = 0.3 * q23;
        const int k = c - (g - 1);
        fm[k] = (wm1 * pm1 + wm2 * pm2 + wm3 * pm3) / (wm1 + wm2 + wm3);
        fp[k] = (wp1 * pp1 + wp2 * pp2 + wp3 * pp3) / (wp1 + wp2 + wp3);
      }
      for (int i = 0; i < n; ++i) {
        dminus[i] = fm[i];
        dplus[i] = fp[i + 1];
      }
      break;
    }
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
