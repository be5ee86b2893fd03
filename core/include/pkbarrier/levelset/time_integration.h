// Total-variation-diminishing Runge–Kutta time stepping (Shu & Osher, J. Comput. Phys. 77,
// 1988; Osher & Fedkiw §3.5) for dV/dτ = L(V):
//   kRk1: V ← V + Δτ L(V)                                                  (forward Euler)
//   kRk2: V1 = V + Δτ L(V);  V ← ½ V + ½ (V1 + Δτ L(V1))                   (Heun)
//   kRk3: V1 = V + Δτ L(V);  V2 = ¾ V + ¼ (V1 + Δτ L(V1));
//         V ← ⅓ V + ⅔ (V2 + Δτ L(V2))
// Each is a convex combination of forward-Euler steps, so it keeps the monotonicity of the
// Euler step under the same CFL bound. Δτ is chosen from the first stage only.
//
// Ownership: TvdRungeKutta owns its two stage arrays (allocated once in the constructor);
// Step allocates nothing. Thread-safety: one instance per thread (Step mutates the stages).
#ifndef PKBARRIER_LEVELSET_TIME_INTEGRATION_H_
#define PKBARRIER_LEVELSET_TIME_INTEGRATION_H_

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace pkbarrier::levelset {

enum class TimeScheme { kRk1, kRk2, kRk3 };
const char* TimeSchemeToString(TimeScheme scheme);  // "rk1", "rk2", "rk3"
// Returns false (and leaves *scheme unchanged) for an unknown name.
bool StringToTimeScheme(const std::string& name, TimeScheme* scheme);
int TimeSchemeOrder(TimeScheme scheme);  // 1, 2, 3

class TvdRungeKutta {
 public:
  // rhs(v, dvdt) writes L(v) (size entries) and returns a rate r used for the step size:
  // for the level set r = max_x Σ_i α_i/Δx_i (1/time units); only the first stage's is used.
  using Rhs = std::function<double(const double* v, double* dvdt)>;
  // Maps the first stage's rate to Δτ (e.g. min(cfl/r, time left)).
  using StepSize = std::function<double(double rate)>;

  TvdRungeKutta(TimeScheme scheme, std::size_t size);

  // Advances v (size entries) by one step in place and returns Δτ. If StepSize returns a
  // non-finite or non-positive Δτ, v is left unchanged and that value is returned.
  double Step(const Rhs& rhs, const StepSize& step_size, double* v);

  TimeScheme scheme() const { return scheme_; }

 private:
  TimeScheme scheme_;
  std::vector<double> stage_, rate_;
};

}  // namespace pkbarrier::levelset

#endif  // PKBARRIER_LEVELSET_TIME_INTEGRATION_H_
