// Admissible end points of the CV game (thesis ch. IV; SPEC §3).
//
// At t_f, x4 = 0 (only relative heading matters), P is on contour "a" and boresighted.
// The contour point is parameterised by the angle θ ∈ (0, π) from the rear of the
// ellipse: p = −a cos θ, q = ±K a sin θ (x1 = p − offset, x2 = q at x4 = 0); θ = 0 is
// the rear vertex (farthest from E), θ = π the front vertex. The transversality
// conditions (3-9, 4-10) give λ(t_f) = φ_x + ν χ_x with χ the tan form (4-3), and
// H(t_f) = 0 (3-11) with the saddle-point controls is one scalar equation in θ per ν.
#ifndef PKBARRIER_ENDPOINTS_H_
#define PKBARRIER_ENDPOINTS_H_

#include <cmath>
#include <vector>

#include "pkbarrier/game.h"
#include "pkbarrier/run_context.h"
#include "pkbarrier/status.h"

namespace pkbarrier {

enum class HalfPlane { kUpper, kLower };  // q(t_f) > 0 or q(t_f) < 0
const char* HalfPlaneToString(HalfPlane half);

// The state on contour `target` at angle θ, boresighted, with x4 = 0.
State ContourState(const TerminalContour& target, HalfPlane half, double theta_rad);
// λ(t_f) = φ_x + ν χ_x (4-10).
Costate TerminalCostate(const TerminalContour& target, const State& x, double nu);
// H(t_f) as a function of θ for one ν, with the saddle-point controls (4-11). Since
// λ(t_f) = φ_x + ν χ_x with χ_x4 = 0, it splits as H = A(θ) + ν B(θ) − |ν| C(θ):
// A = φ_x1 ẋ1 + φ_x2 ẋ2 + |φ_x4| g u_emax/V_e (the ν = 0 Hamiltonian),
// B = χ_x1 ẋ1 + χ_x2 ẋ2, C = sec² x3 · g u_pmax/V_p. A sweep over ν reuses A, B, C.
struct TerminalHamiltonianTerms {
  double a = 0.0, b = 0.0, c = 0.0;
  double At(double nu) const { return a + nu * b - std::abs(nu) * c; }
};
TerminalHamiltonianTerms TerminalHamiltonianTermsAt(const CvGame& game, HalfPlane half,
                                                    double theta_rad);
double TerminalHamiltonian(const CvGame& game, HalfPlane half, double theta_rad, double nu);

struct EndPointOptions {
  // θ samples on (0, π) used to bracket roots. 2 roots per ν are typical; finer
  // sampling only matters if roots come closer than π/samples.
  int contour_samples = 400;
  // Root tolerance in θ (rad). 1e-13 rad ≈ 3e-10 ft on a 2000 ft contour.
  double theta_tolerance_rad = 1e-13;
  // Forward-time check window (s): how long P_K is followed under boresight hold.
  double forward_check_s = 5.0;
  // A contour point is inside the envelope when H(t_f; ν = 0) ≥ −this × the scale of H's
  // terms (|λ1 ẋ1| + |λ2 ẋ2| + |λ4 ẋ4|): the ν = 0 roots themselves are then inside.
  double envelope_tolerance = 1e-9;
};

// Result of the forward-time check at one end point (thesis ch. IV, "End Point
// Envelope"): forward in time from t_f, P holds boresight while E flies its optimal t_f
// turn, until dP_K/dt ≤ 0 (the ν = 0 locus is reached) or the window ends.
struct ForwardCheck {
  double pk_rate_per_s = 0.0;      // dP_K/dt at t_f under boresight hold (analytic)
  double pk_gain = 0.0;            // P_K(stop) − P_K(t_f) ≥ 0: what P gains by holding on
  double time_to_locus_s = -1.0;   // time until dP_K/dt ≤ 0 (0 if it is already); −1 if not within the window
  bool boresight_holdable = true;  // P's required turn rate stayed within u_pmax
  bool pk_increases = false;       // P_K rises while boresight is held: P would not stop here
};

struct EndPoint {
  double nu = 0.0;
  HalfPlane half_plane = HalfPlane::kUpper;
  int branch = 0;             // index of the root for this (ν, half plane), rear (θ small) first
  double theta_rad = 0.0;     // contour angle
  State x;                    // x(t_f)
  Costate lambda;             // λ(t_f)
  double hamiltonian_residual = 0.0;  // |H(t_f)| after refinement
  Controls controls;          // u(t_f⁻): sign of λ, or of −λ̇ where λ = 0 (SPEC §3)
  // H(t_f; ν = 0) ≥ 0 at this contour point: P_K does not rise while P holds boresight
  // (the ν = 0 locus is the boundary and counts as inside).
  bool inside_envelope = true;
  ForwardCheck forward;
  // Outside the ν = 0 envelope (the thesis discards these; we keep and flag them). The
  // forward check is the independent, integrated evidence for the same verdict.
  bool spurious = false;
};

struct EndPointEnvelope {
  bool defined = false;        // exactly two ν = 0 roots were found in the half plane
  double theta_min_rad = 0.0;  // the arc of valid end points, θ ∈ [min, max]
  double theta_max_rad = 0.0;
};

struct EndPointSet {
  Status status = Status::kOk;
  std::string message;
  std::vector<EndPoint> points;              // every root, both half planes, ordered by ν
  std::vector<double> nus_without_root;      // requested ν with no root in either half plane
  EndPointEnvelope upper_envelope, lower_envelope;
};

// Every root of H(t_f) = 0 for every ν in `nus`, in both half planes.
EndPointSet FindEndPoints(const CvGame& game, const std::vector<double>& nus,
                          const EndPointOptions& options = {}, const RunContext& run = {});

// The roots for one ν in one half plane (no envelope or forward check).
std::vector<EndPoint> EndPointsForNu(const CvGame& game, HalfPlane half, double nu,
                                     const EndPointOptions& options = {});

// The loci of Figs 4–5: for each ν and half plane, the end points as the contour
// varies (one point per root per contour).
struct EndPointLocusPoint {
  double semi_minor_ft = 0.0;
  double pk = 0.0;
  int branch = 0;
  State x;
  bool spurious = false;
};
struct EndPointLocus {
  double nu = 0.0;
  HalfPlane half_plane = HalfPlane::kUpper;
  std::vector<EndPointLocusPoint> points;  // by increasing semi_minor_ft, then branch
};
std::vector<EndPointLocus> EndPointLoci(const CvGame& game, const std::vector<double>& nus,
                                        const std::vector<double>& semi_minors_ft,
                                        const EndPointOptions& options = {},
                                        const RunContext& run = {});

// The controls at t_f⁻ (just before t_f): u_p = −u_pmax sgn(λ3), u_e = u_emax sgn(λ4);
// where λ3 (λ4) is zero the sign comes from λ̇ because λ(t_f − dt) ≈ λ(t_f) − λ̇ dt.
Controls TerminalControls(const CvGame& game, const State& x, const Costate& lambda);

// Sets inside_envelope, forward and spurious of one end point.
void ClassifyEndPoint(const CvGame& game, const EndPointOptions& options, EndPoint* end_point);

ForwardCheck ForwardTimeCheck(const CvGame& game, const EndPoint& end_point, double duration_s);

}  // namespace pkbarrier

#endif  // PKBARRIER_ENDPOINTS_H_
