// Lax–Friedrichs numerical Hamiltonian (Osher & Shu 1991; ToolboxLS termLaxFriedrichs.m;
// hj_reachability time_integration.lax_friedrichs_numerical_hamiltonian):
//   Ĥ(x, D⁻, D⁺) = H(x, (D⁺ + D⁻)/2) − Σ_i α_i (D⁺_i − D⁻_i)/2,
// the monotone flux for V_s + H(x, ∇V) = 0 evolved forward in s when α_i ≥ |∂H/∂p_i|.
// The dissipation coefficients α_i come from Hamiltonian::PartialMaxMagnitudes:
//   kGlobal: α_i = max over the grid of α_i(x) with the gradient box spanning all nodes'
//            [min(D⁻,D⁺), max(D⁻,D⁺)] (ToolboxLS artificialDissipationGLF; robust, more
//            diffusive);
//   kLocal:  α_i at the node, with the box of that node's own D⁻_i, D⁺_i (hj_reachability's
//            local_local_lax_friedrichs; less diffusive; the CFL step then uses
//            max_x Σ_i α_i(x)/Δx_i).
// Thread-safety: a pure function; safe to call concurrently.
#ifndef PKBARRIER_LEVELSET_NUMERICAL_HAMILTONIAN_H_
#define PKBARRIER_LEVELSET_NUMERICAL_HAMILTONIAN_H_

#include <string>

#include "pkbarrier/levelset/hamiltonian.h"

namespace pkbarrier::levelset {

enum class Dissipation { kGlobal, kLocal };
const char* DissipationToString(Dissipation dissipation);  // "global", "local"
// Returns false (and leaves *dissipation unchanged) for an unknown name.
bool StringToDissipation(const std::string& name, Dissipation* dissipation);

// Ĥ at one node: x, dminus, dplus, alpha have h.dims() entries. `sign` = ±1 multiplies H
// before the flux is formed (sign = −1 gives the flux of −H, used for backward time; α is
// unchanged since |∂(−H)/∂p| = |∂H/∂p|).
double LaxFriedrichs(const Hamiltonian& h, const double* x, const double* dminus, const double* dplus,
                     const double* alpha, double sign = 1.0);

}  // namespace pkbarrier::levelset

#endif  // PKBARRIER_LEVELSET_NUMERICAL_HAMILTONIAN_H_
