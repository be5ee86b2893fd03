// Bracketing scalar root finding. Used where the function has kinks (H(t_f) has one
// where λ4 changes sign, SPEC §3), so Newton is not safe.
#ifndef PKBARRIER_ROOT_FINDING_H_
#define PKBARRIER_ROOT_FINDING_H_

#include <functional>
#include <vector>

namespace pkbarrier {

struct BracketedRoot {
  double x = 0.0;
  double residual = 0.0;
  int iterations = 0;
  bool converged = false;
};

// Brent's method on [a, b] with f(a), f(b) of opposite sign (or one of them zero).
// Stops when the bracket is narrower than x_tolerance (absolute). Throws
// std::invalid_argument if the bracket does not straddle a root.
BracketedRoot BrentRoot(const std::function<double(double)>& f, double a, double b,
                        double fa, double fb, double x_tolerance, int max_iterations = 200);

// Evaluates f on `grid` (increasing), and refines every sign change between neighbours
// (and every exact zero) with BrentRoot. Non-finite samples break brackets.
std::vector<BracketedRoot> AllRootsOnGrid(const std::function<double(double)>& f,
                                          const std::vector<double>& grid, double x_tolerance);

}  // namespace pkbarrier

#endif  // PKBARRIER_ROOT_FINDING_H_
