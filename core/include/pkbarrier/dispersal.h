// The singular arc and the dispersal-surface point x_DS on the p axis (thesis ch. V,
// Appendices B and C; SPEC §4).
//
// 1. Singular arc. For ν < 0, λ3(t_f) < 0 and P turns at +u_pmax. The arc needs λ3 = 0
//    and λ̇3 = 0 together (5-8, 5-9): a tangency of λ3 to zero. With P's arc held
//    (no switching), let G(ν) = λ3 at its first local maximum in backward time (found
//    as a CVODE root of λ̇3, so a grazing double root is never missed the way a
//    step-end sign check misses it). G is smooth and G(ν*) = 0 at the tangency; ν* is
//    bracketed on a ν grid and refined with Brent. At a maximum with u_p = +u_pmax,
//    λ1 cos x3 + λ2 sin x3 < 0: the branch (cos x3, sin x3) = −(λ1, λ2)/|(λ1, λ2)| that
//    satisfies the Kelley condition (B-15); it is checked, not assumed.
// 2. Switch time. On the arc u_p = 0 (5-11); P may leave it at any time with ±u_pmax.
//    F(Δ, s) = relative heading at the first q = 0 crossing after a dwell Δ and exit
//    sign s. x_DS is where F = 0 (the trajectory meets its mirror image with equal
//    states, "co-heading", ch. V), bracketed on a Δ grid (brackets across ±π rejected)
//    and refined with Brent.
// 3. λ(t0) at x_DS: the influence functions ΔJ̄ = λ(t0)ᵀ Δx(t0) (C-20), in the x frame
//    and in the E-body frame; the mirror trajectory has λ2, λ3, λ4 of opposite sign.
#ifndef PKBARRIER_DISPERSAL_H_
#define PKBARRIER_DISPERSAL_H_

#include <string>
#include <vector>

#include "pkbarrier/backward.h"
#include "pkbarrier/endpoints.h"

namespace pkbarrier {

struct DispersalOptions {
  // ν search interval (ν < 0) and the number of grid samples used to bracket ν*.
  // The thesis explored −3 ≤ ν ≤ 0.4; ν* of the chapter V case is about −0.05.
  double nu_min = -3.0;
  double nu_max = -1e-3;
  int nu_samples = 60;
  // Tolerance on ν* (absolute). G'(ν) ≈ 1.3, so 1e-13 in ν is ≈ 1e-13 in λ3.
  double nu_tolerance = 1e-13;
  // Switch-time search: dwell Δ on the arc in [0, max_dwell_s], bracketed on this many
  // samples per exit sign, refined to dwell_tolerance_s.
  double max_dwell_s = 30.0;
  int dwell_samples = 61;
  double dwell_tolerance_s = 1e-11;
  // Backward horizon for the searches, s (the tangency must occur within it).
  double search_horizon_s = 40.0;
  // Integration settings (tolerances) for all trajectories; horizon and stops are set
  // by the search. Dense samples for the two reported trajectories at this spacing.
  BackwardOptions integration;
  EndPointOptions end_points;

  bool IsValid(std::string* error) const;
};

// One tangency candidate found by the ν search.
struct SingularArcCandidate {
  double nu = 0.0;
  int branch = 0;
  double theta_rad = 0.0;
  double enter_time_s = 0.0;  // t of the tangency (< 0)
  State x_enter;
  Costate lambda_enter;
  double lambda3_residual = 0.0;   // |λ3| at the tangency after refinement
  double kelley_cosine = 0.0;      // (cos x3, sin x3)·(λ1, λ2)/|(λ1, λ2)|: −1 on the Kelley branch
  bool kelley_ok = false;
  bool end_point_spurious = false;
};

struct DispersalPoint {
  double t0_s = 0.0;  // t at x_DS (< 0)
  double p_ft = 0.0, q_ft = 0.0;
  double relative_heading_rad = 0.0;
  State x;            // x(t0) on trajectory 1 (q(t_f) > 0)
};

// What an x_DS result holds in either game (DispersalResult here, VvDispersalResult of
// vv/dispersal.h): the status, the end point of trajectory 1, the two trajectories from t_f
// to x_DS and their costates there, the influence functions ΔJ̄ = λ(t0)ᵀ Δx(t0) (C-20).
// `Traj` is the game's trajectory (trajectory.h), `EBody` its E-body costate.
template <class Traj, class EBody>
struct BasicDispersalResult {
  using CostateType = typename Traj::PointType::CostateType;

  Status status = Status::kOk;
  std::string message;
  EndPoint end_point;               // trajectory 1's end point (q(t_f) > 0)
  CostateType lambda_t0;            // trajectory 1, x frame
  CostateType lambda_t0_mirror;     // trajectory 2 (the mirror), x frame
  EBody lambda_t0_ebody;            // trajectory 1, (p, q, ψ) frame (VV: and the speeds)
  EBody lambda_t0_ebody_mirror;
  Traj trajectory;                  // t_f → x_DS, trajectory 1
  Traj mirror;                      // t_f → x_DS, trajectory 2 (integrated, not mirrored)
  int trajectories_integrated = 0;  // work done by the searches
};

// The ch. V result: the singular arc used, the switch time on it and x_DS.
struct DispersalResult : BasicDispersalResult<Trajectory, EBodyCostate> {
  std::vector<SingularArcCandidate> candidates;  // every tangency found
  SingularArcCandidate arc;                      // the one used
  double dwell_s = 0.0;                          // time on the singular arc
  int exit_sign = 0;                             // P's control leaving the arc, ±1
  DispersalPoint x_ds;
};

// G(ν) of step 1 for the end point nearest `theta_hint_rad`; NaN where no maximum occurs
// within the horizon or no end point exists. A CVODE failure also gives NaN and, when
// `failure` is given, its message there (so the search can report kSolverFailure).
double FirstLambda3Maximum(const CvGame& game, double nu, double theta_hint_rad,
                           const DispersalOptions& options, BackwardIntegrator* integrator,
                           SingularArcCandidate* candidate = nullptr,
                           std::string* failure = nullptr);

DispersalResult FindDispersalPoint(const CvGame& game, const DispersalOptions& options = {},
                                   const RunContext& run = {});

}  // namespace pkbarrier

#endif  // PKBARRIER_DISPERSAL_H_
