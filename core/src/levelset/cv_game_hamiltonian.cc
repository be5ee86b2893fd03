#include "pkbarrier/levelset/cv_game_hamiltonian.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "pkbarrier/levelset/simd_clones.h"

namespace pkbarrier::levelset {

CvGameHamiltonian::CvGameHamiltonian(const CvGameParameters& parameters) : parameters_(parameters) {
  const CvGameParameters& q = parameters_;
  auto check = [](double v, const char* name) {
    if (!std::isfinite(v) || v < 0.0) {
      throw std::invalid_argument(std::string("CvGameHamiltonian: ") + name + " must be finite and >= 0 (got " +
                                  std::to_string(v) + ")");
    }
  };
  check(q.pursuer_speed, "pursuer_speed");
  check(q.evader_speed, "evader_speed");
  check(q.pursuer_max_turn, "pursuer_max_turn");
  check(q.evader_max_turn, "evader_max_turn");
  if (q.pursuer_speed == 0.0) throw std::invalid_argument("CvGameHamiltonian: pursuer_speed must be > 0");
}

CvGameHamiltonian CvGameHamiltonian::FromAir3d(const Air3dParameters& a) {
  CvGameParameters p;
  p.pursuer_speed = a.v_b;
  p.evader_speed = a.v_a;
  p.pursuer_max_turn = a.b_max;
  p.evader_max_turn = a.a_max;
  return CvGameHamiltonian(p);
}

double CvGameHamiltonian::Evaluate(const double* x, const double* p) const {
  const CvGameParameters& q = parameters_;
  const double c = std::cos(x[2]), s = std::sin(x[2]);
  return p[0] * (q.pursuer_speed * c - q.evader_speed) + p[1] * q.pursuer_speed * s -
         q.pursuer_max_turn * std::abs(p[2]) + q.evader_max_turn * std::abs(p[0] * x[1] - p[1] * x[0] - p[2]);
}

void CvGameHamiltonian::FillNodeCache(const double* x, double* cache) const {
  cache[0] = std::cos(x[2]);
  cache[1] = std::sin(x[2]);
}

double CvGameHamiltonian::EvaluateCached(const double* x, const double* cache, const double* p) const {
  const CvGameParameters& q = parameters_;
  return p[0] * (q.pursuer_speed * cache[0] - q.evader_speed) + p[1] * q.pursuer_speed * cache[1] -
         q.pursuer_max_turn * std::abs(p[2]) + q.evader_max_turn * std::abs(p[0] * x[1] - p[1] * x[0] - p[2]);
}

namespace {

// EvaluateCached's formula for the n nodes (x0, x1, ψ_k) of a ψ line, cache = (cos ψ_k,
// sin ψ_k) pairs; the same operations in the same order (bit-identical to it).
PKB_LEVELSET_SIMD_CLONES
void EvaluateCvGameLine(const CvGameParameters& q, double x0, double x1, int n, const double* p0, const double* p1,
                        const double* p2, const double* cache, double* h) {
  const double vp = q.pursuer_speed, ve = q.evader_speed, wp = q.pursuer_max_turn, we = q.evader_max_turn;
  for (int k = 0; k < n; ++k) {
    const double c = cache[2 * k], s = cache[2 * k + 1];
    h[k] = p0[k] * (vp * c - ve) + p1[k] * vp * s - wp * std::abs(p2[k]) + we * std::abs(p0[k] * x1 - p1[k] * x0 - p2[k]);
  }
}

}  // namespace

void CvGameHamiltonian::EvaluateLine(const double* x, const double* last, int n, const double* const* p,
                                     const double* cache, double* h) const {
  if (cache == nullptr) {
    Hamiltonian::EvaluateLine(x, last, n, p, cache, h);
    return;
  }
  EvaluateCvGameLine(parameters_, x[0], x[1], n, p[0], p[1], p[2], cache, h);
}

void CvGameHamiltonian::PartialMaxMagnitudes(const double* x, const double* /*p_lo*/, const double* /*p_hi*/,
                                             double* alpha) const {
  const CvGameParameters& q = parameters_;
  alpha[0] = std::abs(q.pursuer_speed * std::cos(x[2]) - q.evader_speed) + q.evader_max_turn * std::abs(x[1]);
  alpha[1] = q.pursuer_speed * std::abs(std::sin(x[2])) + q.evader_max_turn * std::abs(x[0]);
  alpha[2] = q.pursuer_max_turn + q.evader_max_turn;
}

std::array<double, 3> CvGameHamiltonian::Dynamics(const double* x, double omega_p, double omega_e) const {
  const CvGameParameters& q = parameters_;
  return {q.pursuer_speed * std::cos(x[2]) - q.evader_speed + omega_e * x[1],
          q.pursuer_speed * std::sin(x[2]) - omega_e * x[0], omega_p - omega_e};
}

void CvGameHamiltonian::OptimalControls(const double* x, const double* p, double* omega_p, double* omega_e) const {
  auto sgn = [](double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); };
  *omega_p = -parameters_.pursuer_max_turn * sgn(p[2]);
  *omega_e = parameters_.evader_max_turn * sgn(p[0] * x[1] - p[1] * x[0] - p[2]);
}

}  // namespace pkbarrier::levelset
