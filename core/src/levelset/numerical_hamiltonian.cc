#include "pkbarrier/levelset/numerical_hamiltonian.h"

#include "pkbarrier/levelset/grid.h"

namespace pkbarrier::levelset {

const char* DissipationToString(Dissipation dissipation) {
  switch (dissipation) {
    case Dissipation::kGlobal: return "global";
    case Dissipation::kLocal: return "local";
  }
  return "unknown";
}

bool StringToDissipation(const std::string& name, Dissipation* dissipation) {
  for (Dissipation d : {Dissipation::kGlobal, Dissipation::kLocal}) {
    if (name == DissipationToString(d)) {
      *dissipation = d;
      return true;
    }
  }
  return false;
}

double LaxFriedrichs(const Hamiltonian& h, const double* x, const double* dminus, const double* dplus,
                     const double* alpha, double sign) {
  const int n = h.dims();
  double p[Grid::kMaxDims];
  double diss = 0.0;
  for (int i = 0; i < n; ++i) {
    p[i] = 0.5 * (dminus[i] + dplus[i]);
    diss += alpha[i] * 0.5 * (dplus[i] - dminus[i]);
  }
  return sign * h.Evaluate(x, p) - diss;
}

}  // namespace pkbarrier::levelset
