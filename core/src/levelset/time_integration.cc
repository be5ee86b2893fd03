#include "pkbarrier/levelset/time_integration.h"

#include <cmath>

namespace pkbarrier::levelset {

const char* TimeSchemeToString(TimeScheme scheme) {
  switch (scheme) {
    case TimeScheme::kRk1: return "rk1";
    case TimeScheme::kRk2: return "rk2";
    case TimeScheme::kRk3: return "rk3";
  }
  return "unknown";
}

bool StringToTimeScheme(const std::string& name, TimeScheme* scheme) {
  for (TimeScheme s : {TimeScheme::kRk1, TimeScheme::kRk2, TimeScheme::kRk3}) {
    if (name == TimeSchemeToString(s)) {
      *scheme = s;
      return true;
    }
  }
  return false;
}

int TimeSchemeOrder(TimeScheme scheme) {
  switch (scheme) {
    case TimeScheme::kRk1: return 1;
    case TimeScheme::kRk2: return 2;
    case TimeScheme::kRk3: return 3;
  }
  return 1;
}

TvdRungeKutta::TvdRungeKutta(TimeScheme scheme, std::size_t size)
    : scheme_(scheme), stage_(size), rate_(size) {}

double TvdRungeKutta::Step(const Rhs& rhs, const StepSize& step_size, double* v) {
  const std::size_t n = stage_.size();
  double* u = stage_.data();
  double* k = rate_.data();
  const double r = rhs(v, k);
  const double dt = step_size(r);
  if (!std::isfinite(dt) || dt <= 0.0) return dt;
  if (scheme_ == TimeScheme::kRk1) {
    for (std::size_t i = 0; i < n; ++i) v[i] += dt * k[i];
    return dt;
  }
  for (std::size_t i = 0; i < n; ++i) u[i] = v[i] + dt * k[i];
  rhs(u, k);
  if (scheme_ == TimeScheme::kRk2) {
    for (std::size_t i = 0; i < n; ++i) v[i] = 0.5 * v[i] + 0.5 * (u[i] + dt * k[i]);
    return dt;
  }
  for (std::size_t i = 0; i < n; ++i) u[i] = 0.75 * v[i] + 0.25 * (u[i] + dt * k[i]);
  rhs(u, k);
  for (std::size_t i = 0; i < n; ++i) v[i] = v[i] / 3.0 + 2.0 / 3.0 * (u[i] + dt * k[i]);
  return dt;
}

}  // namespace pkbarrier::levelset
