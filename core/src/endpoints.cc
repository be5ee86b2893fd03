#include "pkbarrier/endpoints.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pkbarrier/root_finding.h"

namespace pkbarrier {
namespace {

double Sign(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

// H's ν-independent terms on the θ grid of one half plane, for sweeps over ν.
struct ContourTable {
  std::vector<double> theta;
  std::vector<TerminalHamiltonianTerms> terms;
};

std::vector<double> ThetaGrid(int samples);

ContourTable MakeContourTable(const CvGame& game, HalfPlane half, int samples) {
  ContourTable table;
  table.theta = ThetaGrid(samples);
  table.terms.reserve(table.theta.size());
  for (double th : table.theta) table.terms.push_back(TerminalHamiltonianTermsAt(game, half, th));
  return table;
}

// Every root in θ of H(θ; ν): sign changes on the table, refined with Brent on the full
// expression; ordered by θ (rear first).
std::vector<BracketedRoot> RootsOnTable(const CvGame& game, HalfPlane half, const ContourTable& table,
                                        double nu, double tolerance) {
  std::vector<BracketedRoot> roots;
  const auto h = [&](double th) { return TerminalHamiltonian(game, half, th, nu); };
  double prev = 0.0;
  for (std::size_t i = 0; i < table.theta.size(); ++i) {
    const double v = table.terms[i].At(nu);
    if (v == 0.0) {
      roots.push_back({table.theta[i], 0.0, 0, true});
    } else if (i > 0 && prev != 0.0 && (v > 0.0) != (prev > 0.0)) {
      roots.push_back(BrentRoot(h, table.theta[i - 1], table.theta[i], prev, v, tolerance));
    }
    prev = v;
  }
  return roots;
}

std::vector<double> ThetaGrid(int samples) {
  std::vector<double> grid;
  grid.reserve(static_cast<std::size_t>(samples) + 1);
  // Open interval (0, π): the vertices have x2 = 0 where the end point degenerates.
  for (int i = 1; i < samples; ++i) grid.push_back(M_PI * i / samples);
  return grid;
}

EndPointEnvelope EnvelopeOf(const CvGame& game, HalfPlane half, const ContourTable& table,
                            const EndPointOptions& options) {
  // The ν = 0 Hamiltonian is dφ/dt while P holds boresight against E's optimal turn
  // (λ3 = 0 removes P's turn; χ is held). Where it is ≥ 0, P_K does not rise: these
  // are the valid end points. Its roots are the ν = 0 locus (thesis Figs 4–5).
  // Reported when {θ : A(θ) ≥ 0} is one arc; its ends are the refined roots.
  EndPointEnvelope env;
  int arcs = 0;
  bool in = false;
  std::size_t lo = 0, hi = 0;
  for (std::size_t i = 0; i < table.theta.size(); ++i) {
    const bool ok = table.terms[i].a >= 0.0;
    if (ok && !in && ++arcs == 1) lo = i;
    if (ok) hi = i;
    in = ok;
  }
  if (arcs != 1) return env;
  env.defined = true;
  env.theta_min_rad = table.theta[lo];
  env.theta_max_rad = table.theta[hi];
  for (const BracketedRoot& r : RootsOnTable(game, half, table, 0.0, options.theta_tolerance_rad)) {
    if (lo > 0 && r.x >= table.theta[lo - 1] && r.x <= table.theta[lo]) env.theta_min_rad = r.x;
    if (hi + 1 < table.theta.size() && r.x >= table.theta[hi] && r.x <= table.theta[hi + 1]) env.theta_max_rad = r.x;
  }
  return env;
}

}  // namespace

const char* HalfPlaneToString(HalfPlane half) { return half == HalfPlane::kUpper ? "upper" : "lower"; }

State ContourState(const TerminalContour& target, HalfPlane half, double theta) {
  const double a = target.semi_minor_ft, k = target.model.eccentricity_k;
  const double sign = half == HalfPlane::kUpper ? 1.0 : -1.0;
  State x;
  x[0] = -a * std::cos(theta) - target.model.offset_ft;  // p − offset at x4 = 0
  x[1] = sign * k * a * std::sin(theta);                  // q at x4 = 0
  x[2] = BoresightHeading(x[0], x[1]);
  x[3] = 0.0;
  return x;
}

Costate TerminalCostate(const TerminalContour& target, const State& x, double nu) {
  return target.PhiGradient(x) + nu * TanBoresightGradient(x);  // (3-9, 4-10)
}

TerminalHamiltonianTerms TerminalHamiltonianTermsAt(const CvGame& game, HalfPlane half, double theta) {
  const State x = ContourState(game.target, half, theta);
  const Eigen::Vector4d phi = game.target.PhiGradient(x);
  const Eigen::Vector4d chi = TanBoresightGradient(x);
  const State f = CvDynamics(game, x, 0.0, 0.0);  // ẋ1, ẋ2 (ẋ3, ẋ4 enter through |λ|)
  TerminalHamiltonianTerms t;
  t.a = phi[0] * f[0] + phi[1] * f[1] + std::abs(phi[3]) * game.EvaderMaxTurnRate();
  t.b = chi[0] * f[0] + chi[1] * f[1];
  t.c = std::abs(chi[2]) * game.PursuerMaxTurnRate();
  return t;
}

double TerminalHamiltonian(const CvGame& game, HalfPlane half, double theta, double nu) {
  return TerminalHamiltonianTermsAt(game, half, theta).At(nu);  // (4-11)
}

Controls TerminalControls(const CvGame& game, const State& x, const Costate& lambda) {
  const Costate rate = CvCostateRate(game, x, lambda);
  // λ(t_f − dt) ≈ λ(t_f) − λ̇ dt: where λ = 0 its sign just before t_f is −sgn(λ̇).
  const double s3 = lambda[2] != 0.0 ? Sign(lambda[2]) : -Sign(rate[2]);
  const double s4 = lambda[3] != 0.0 ? Sign(lambda[3]) : -Sign(rate[3]);
  return {-game.pursuer_u_max * s3, game.evader_u_max * s4};
}

ForwardCheck ForwardTimeCheck(const CvGame& game, const EndPoint& ep, double duration) {
  // Forward in time from t_f: P keeps its heading on the line of sight (boresight held,
  // x3 = atan2(−x2, −x1)), E flies its optimal t_f turn. States (x1, x2, x4); RK4 with
  // 0.01 s steps (the motion's time scale is 1/ω ≈ 5 s).
  ForwardCheck check;
  const double vp = game.pursuer_speed_ft_s, ve = game.evader_speed_ft_s;
  const double omega_e = game.gravity_ft_s2 * ep.controls.evader / ve;
  const double omega_p_max = game.PursuerMaxTurnRate();
  const double r = game.target.semi_minor_ft / game.target.model.zero_contour_semi_minor_ft;
  auto full_state = [](const Eigen::Vector3d& y) {
    return State(y[0], y[1], BoresightHeading(y[0], y[1]), y[2]);
  };
  auto rate = [&](const Eigen::Vector3d& y) {
    const double x3 = BoresightHeading(y[0], y[1]);
    return Eigen::Vector3d(vp * std::cos(x3) - ve * std::cos(y[2]),
                           vp * std::sin(x3) - ve * std::sin(y[2]), omega_e);
  };
  auto los_rate = [&](const Eigen::Vector3d& y, const Eigen::Vector3d& f) {
    return (y[0] * f[1] - y[1] * f[0]) / (y[0] * y[0] + y[1] * y[1]);
  };
  auto pk_rate = [&](const Eigen::Vector3d& y) {
    const Eigen::Vector3d f = rate(y);
    const State fx(f[0], f[1], los_rate(y, f), f[2]);
    return -r * r * game.target.PhiGradient(full_state(y)).dot(fx);
  };
  Eigen::Vector3d y(ep.x[0], ep.x[1], ep.x[3]);
  const double pk0 = game.target.PkAt(ep.x);
  check.pk_rate_per_s = pk_rate(y);
  // P_K rates here are O(1e-2)/s; on the ν = 0 locus the analytic rate is round-off
  // (≈ 1e-16/s), which must not count as rising.
  constexpr double kPkRateNoisePerS = 1e-12;
  if (check.pk_rate_per_s <= kPkRateNoisePerS) {
    check.time_to_locus_s = 0.0;  // already on or inside the envelope: nothing to follow
    check.boresight_holdable = std::abs(los_rate(y, rate(y))) <= omega_p_max;
    return check;
  }
  const double h = 0.01;
  const int steps = std::max(1, static_cast<int>(std::ceil(duration / h)));
  for (int i = 0; i < steps; ++i) {
    if (std::abs(los_rate(y, rate(y))) > omega_p_max) check.boresight_holdable = false;
    const Eigen::Vector3d k1 = rate(y), k2 = rate(y + 0.5 * h * k1), k3 = rate(y + 0.5 * h * k2),
                          k4 = rate(y + h * k3);
    y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    check.pk_gain = std::max(check.pk_gain, game.target.PkAt(full_state(y)) - pk0);
    if (pk_rate(y) <= 0.0) {
      check.time_to_locus_s = (i + 1) * h;
      break;
    }
  }
  check.pk_increases = check.pk_gain > 0.0;
  return check;
}

void ClassifyEndPoint(const CvGame& game, const EndPointOptions& options, EndPoint* ep) {
  const Costate l0 = TerminalCostate(game.target, ep->x, 0.0);
  const State f = CvDynamics(game, ep->x, ep->controls.pursuer, ep->controls.evader);
  const double scale = std::abs(l0[0] * f[0]) + std::abs(l0[1] * f[1]) + std::abs(l0[3] * f[3]);
  ep->inside_envelope = CvOptimalHamiltonian(game, ep->x, l0) >= -options.envelope_tolerance * scale;
  ep->forward = ForwardTimeCheck(game, *ep, options.forward_check_s);
  ep->spurious = !ep->inside_envelope;
}

namespace {

std::vector<EndPoint> EndPointsOnTable(const CvGame& game, HalfPlane half, double nu,
                                       const ContourTable& table, const EndPointOptions& options) {
  std::vector<EndPoint> points;
  int branch = 0;
  for (const BracketedRoot& r : RootsOnTable(game, half, table, nu, options.theta_tolerance_rad)) {
    EndPoint ep;
    ep.nu = nu;
    ep.half_plane = half;
    ep.branch = branch++;
    ep.theta_rad = r.x;
    ep.x = ContourState(game.target, half, r.x);
    ep.lambda = TerminalCostate(game.target, ep.x, nu);
    ep.hamiltonian_residual = std::abs(CvOptimalHamiltonian(game, ep.x, ep.lambda));
    ep.controls = TerminalControls(game, ep.x, ep.lambda);
    points.push_back(ep);
  }
  return points;
}

}  // namespace

std::vector<EndPoint> EndPointsForNu(const CvGame& game, HalfPlane half, double nu,
                                     const EndPointOptions& options) {
  return EndPointsOnTable(game, half, nu, MakeContourTable(game, half, options.contour_samples), options);
}

std::vector<EndPointLocus> EndPointLoci(const CvGame& game, const std::vector<double>& nus,
                                        const std::vector<double>& semi_minors_ft,
                                        const EndPointOptions& options, const RunContext& run) {
  std::vector<double> contours = semi_minors_ft;
  std::sort(contours.begin(), contours.end());
  std::vector<EndPointLocus> loci;
  for (std::size_t i = 0; i < nus.size(); ++i) {
    for (HalfPlane half : {HalfPlane::kUpper, HalfPlane::kLower}) {
      EndPointLocus locus;
      locus.nu = nus[i];
      locus.half_plane = half;
      for (double a : contours) {
        CvGame g = game;
        g.target.semi_minor_ft = a;
        std::string error;
        if (!g.IsValid(&error)) throw std::invalid_argument(error);
        for (EndPoint& ep : EndPointsForNu(g, half, nus[i], options)) {
          ClassifyEndPoint(g, options, &ep);
          locus.points.push_back({a, g.target.Pk(), ep.branch, ep.x, ep.spurious});
        }
      }
      loci.push_back(std::move(locus));
    }
    if (run.Cancelled()) return loci;
    run.Progress(static_cast<double>(i + 1) / static_cast<double>(nus.size()));
  }
  return loci;
}

// Why spurious roots are rare (derivation, used by the tests): with χ in tan form and
// boresight held at x4 = 0, H(t_f; ν) = H(t_f; 0) − (ν V_e x2 + |ν| r² ω_pmax)/x1², r² =
// x1² + x2². For ν > 0 (q > 0) the bracket is positive; for ν < 0 it is |ν|(r² ω_pmax −
// V_e x2), positive outside the classical BUP circle (4-13). So outside that circle every
// root has H(t_f; 0) ≥ 0, i.e. lies in the envelope: spurious roots need a contour point
// inside the BUP circle, where P cannot hold boresight at all.
EndPointSet FindEndPoints(const CvGame& game, const std::vector<double>& nus,
                          const EndPointOptions& options, const RunContext& run) {
  EndPointSet set;
  std::string error;
  if (!game.IsValid(&error)) throw std::invalid_argument(error);
  const ContourTable upper = MakeContourTable(game, HalfPlane::kUpper, options.contour_samples);
  const ContourTable lower = MakeContourTable(game, HalfPlane::kLower, options.contour_samples);
  set.upper_envelope = EnvelopeOf(game, HalfPlane::kUpper, upper, options);
  set.lower_envelope = EnvelopeOf(game, HalfPlane::kLower, lower, options);
  for (std::size_t i = 0; i < nus.size(); ++i) {
    if (run.Cancelled()) {
      set.status = Status::kCancelled;
      set.message = "cancelled";
      return set;
    }
    const double nu = nus[i];
    std::size_t found = 0;
    for (HalfPlane half : {HalfPlane::kUpper, HalfPlane::kLower}) {
      for (EndPoint& ep : EndPointsOnTable(game, half, nu, half == HalfPlane::kUpper ? upper : lower, options)) {
        ClassifyEndPoint(game, options, &ep);
        set.points.push_back(ep);
        ++found;
      }
    }
    if (found == 0) set.nus_without_root.push_back(nu);
    run.Progress(static_cast<double>(i + 1) / static_cast<double>(nus.size()));
  }
  if (set.points.empty()) {
    set.status = Status::kNoSolution;
    set.message = "H(t_f) = 0 has no root on this contour for any requested nu";
  } else if (!set.nus_without_root.empty()) {
    set.message = std::to_string(set.nus_without_root.size()) +
                  " requested nu value(s) have no end point (listed in nus_without_root)";
  }
  return set;
}

}  // namespace pkbarrier
