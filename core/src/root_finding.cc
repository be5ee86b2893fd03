#include "pkbarrier/root_finding.h"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace pkbarrier {

BracketedRoot BrentRoot(const std::function<double(double)>& f, double a, double b, double fa,
                        double fb, double x_tolerance, int max_iterations) {
  BracketedRoot r;
  if (fa == 0.0) return {a, 0.0, 0, true};
  if (fb == 0.0) return {b, 0.0, 0, true};
  if ((fa > 0.0) == (fb > 0.0)) throw std::invalid_argument("BrentRoot: bracket has no sign change");
  // Brent (1973), "Algorithms for Minimization without Derivatives", ch. 4 (zero).
  double c = a, fc = fa, d = b - a, e = d;
  for (int it = 1; it <= max_iterations; ++it) {
    if ((fb > 0.0) == (fc > 0.0)) {
      c = a;
      fc = fa;
      d = e = b - a;
    }
    if (std::abs(fc) < std::abs(fb)) {
      a = b; b = c; c = a;
      fa = fb; fb = fc; fc = fa;
    }
    const double tol = 2.0 * 2.2e-16 * std::abs(b) + 0.5 * x_tolerance;
    const double m = 0.5 * (c - b);
    if (std::abs(m) <= tol || fb == 0.0) return {b, fb, it, true};
    if (std::abs(e) >= tol && std::abs(fa) > std::abs(fb)) {
      double p, q;
      const double s = fb / fa;
      if (a == c) {
        p = 2.0 * m * s;
        q = 1.0 - s;
      } else {
        const double qq = fa / fc, rr = fb / fc;
        p = s * (2.0 * m * qq * (qq - rr) - (b - a) * (rr - 1.0));
        q = (qq - 1.0) * (rr - 1.0) * (s - 1.0);
      }
      if (p > 0.0) q = -q; else p = -p;
      if (2.0 * p < std::min(3.0 * m * q - std::abs(tol * q), std::abs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = m;
        e = m;
      }
    } else {
      d = m;
      e = m;
    }
    a = b;
    fa = fb;
    b += std::abs(d) > tol ? d : (m > 0.0 ? tol : -tol);
    fb = f(b);
    if (!std::isfinite(fb)) return {b, fb, it, false};
  }
  r = {b, fb, max_iterations, false};
  return r;
}

std::vector<BracketedRoot> AllRootsOnGrid(const std::function<double(double)>& f,
                                          const std::vector<double>& grid, double x_tolerance) {
  std::vector<BracketedRoot> roots;
  if (grid.empty()) return roots;
  double x_prev = grid[0], f_prev = f(x_prev);
  if (f_prev == 0.0) roots.push_back({x_prev, 0.0, 0, true});
  for (std::size_t i = 1; i < grid.size(); ++i) {
    const double x = grid[i], fx = f(x);
    if (fx == 0.0) {
      roots.push_back({x, 0.0, 0, true});
    } else if (std::isfinite(fx) && std::isfinite(f_prev) && f_prev != 0.0 &&
               (fx > 0.0) != (f_prev > 0.0)) {
      roots.push_back(BrentRoot(f, x_prev, x, f_prev, fx, x_tolerance));
    }
    x_prev = x;
    f_prev = fx;
  }
  return roots;
}

}  // namespace pkbarrier
