// Private to core: the CVODE machinery the CV and VV backward integrators share
// (backward.cc, vv/backward.cc): one SUNContext with an Adams–Moulton CVODE instance and
// its fixed-point nonlinear solver, the state, dense-output and tolerance vectors, the
// error handler, lean serial N_Vector operations, the schedule of a planned singular arc
// (SPEC §4: enter at t_s, dwell Δ, exit), what the two models share (BackwardModelCommon),
// and the step loop with its bookkeeping (BackwardRun).
//
// Thread-safety: a CvodeSession is used by one thread at a time (it is an integrator's
// workspace); SingularArcSchedule and BackwardModelCommon are plain values; a BackwardRun
// is one integration's local state.
#ifndef PKBARRIER_CORE_SRC_CVODE_SESSION_H_
#define PKBARRIER_CORE_SRC_CVODE_SESSION_H_

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "pkbarrier/backward.h"  // BackwardOptions, SingularArcPlan
#include "pkbarrier/run_context.h"
#include "pkbarrier/status.h"
#include "pkbarrier/trajectory.h"

namespace pkbarrier::detail {

// The longest state the lean N_Vector operations support.
inline constexpr int kMaxLeanVectorLength = 16;

class CvodeSession {
 public:
  // `dim` ≤ kMaxLeanVectorLength states, `num_roots` root functions; `rhs` and `roots`
  // receive `user_data`. Throws std::runtime_error when SUNDIALS cannot allocate.
  CvodeSession(int dim, int num_roots, CVRhsFn rhs, CVRootFn roots, void* user_data);
  ~CvodeSession();
  CvodeSession(const CvodeSession&) = delete;
  CvodeSession& operator=(const CvodeSession&) = delete;

  void* cvode() const { return cvode_; }
  N_Vector y() const { return y_; }
  N_Vector y_dense() const { return y_dense_; }
  realtype* state() const { return N_VGetArrayPointer(y_); }
  realtype* abstol() const { return N_VGetArrayPointer(abstol_); }
  // After a CV_ROOT_RETURN: which root functions fired (CVodeGetRootInfo; num_roots
  // entries, valid until the next call).
  const int* RootsFound();

  // Per integration: where CVODE's error messages go (RunContext::Diagnostic) and the
  // last one (for a failure's message). `run` must outlive the integration.
  void Begin(const RunContext& run);
  const std::string& last_error() const { return last_error_; }
  // Tolerances (rtol, the abstol vector) and no step-size limit. In CV_ONE_STEP mode
  // CVODE's own mxstep never triggers; callers enforce max_steps.
  void SetTolerances(double rtol);
  // CVodeReInit at t0 with the current state, stopping at `t_stop`.
  void Restart(double t0, double t_stop);

 private:
  void Free();  // releases whatever was allocated (also from a failed constructor)
  static void ErrorHandler(int code, const char* module, const char* function, char* msg, void* user);

  SUNContext context_ = nullptr;
  void* cvode_ = nullptr;
  N_Vector y_ = nullptr;
  N_Vector y_dense_ = nullptr;
  N_Vector abstol_ = nullptr;
  SUNNonlinearSolver solver_ = nullptr;
  const RunContext* run_ = nullptr;
  std::string last_error_;
  std::vector<int> roots_found_;
};

// The segments of a planned singular arc in backward time (absolute t, decreasing): the
// bang arc from t_f to t_enter, the singular arc to t_exit, then the exit arc to t_end.
// Without a plan there is one segment to t_end.
class SingularArcSchedule {
 public:
  SingularArcSchedule(const std::optional<SingularArcPlan>& plan, double t_end);

  bool planned() const { return planned_; }
  // The next CVODE stop time: t_enter, t_exit or t_end.
  double NextStop() const;
  // The transitions due at t (the start t = 0 or a CV_TSTOP_RETURN): sets *enter and/or
  // *exit and returns true, or returns false when none is (the stop was the horizon).
  bool Advance(double t, bool* enter, bool* exit);
  // Advance, then the callbacks of what is due (enter(t), exit(t), in that order) and
  // restart(t); false (nothing called) when nothing is due.
  template <class Enter, class Exit, class Restart>
  bool AdvanceAndApply(double t, Enter&& enter, Exit&& exit, Restart&& restart) {
    bool entering = false, exiting = false;
    if (!Advance(t, &entering, &exiting)) return false;
    if (entering) enter(t);
    if (exiting) exit(t);
    restart(t);
    return true;
  }
  // True once past the arc (or without a plan).
  bool after_arc() const { return stage_ == 2; }

 private:
  bool planned_ = false;
  double t_end_ = 0.0, t_enter_ = 0.0, t_exit_ = 0.0;
  int stage_ = 2;  // 0: before the arc, 1: on it, 2: after it (or no plan)
};

// What the two integrators' models (their Impl) share besides the step loop: λ1, λ2
// (constant along every extremal, 5-2 / 6-2, so parameters of the right-hand side, not
// integrated), P's switching flags, the domain box, and the root functions and λ3 terms
// the two games write alike. Set between segments only; read by the root functions.
struct BackwardModelCommon {
  double lambda1 = 0.0, lambda2 = 0.0;
  bool pursuer_switching = true;
  // Whether the λ3 root may switch P's arc now. Disarmed before a planned singular arc
  // (the tangency search established λ3 < 0 up to the tangency; the graze itself is
  // not a switch) and after leaving one until λ3's next extremum: λ3 leaves zero like
  // −|(λ1, λ2)| g u_p τ²/2 (consistent with u_p, SPEC §4) and is monotone until λ̇3 = 0,
  // so it cannot cross zero before then; arming earlier would switch on round-off.
  bool pursuer_root_armed = true;
  PqBox box;
  bool has_box = false;

  // Per integration: P's switching and the box of `options`, λ1 and λ2 of λ(t_f), and
  // the absolute tolerances of x1..x4 at abstol[0..3] (positions, then headings).
  void Configure(const BackwardOptions& options, double lambda1_tf, double lambda2_tf, realtype* abstol) {
    pursuer_switching = options.pursuer_switching;
    has_box = options.box.has_value();
    if (has_box) box = *options.box;
    lambda1 = lambda1_tf;
    lambda2 = lambda2_tf;
    abstol[0] = abstol[1] = options.atol_position_ft;
    abstol[2] = abstol[3] = options.atol_heading_rad;
  }
  // The box roots at the E-body position pq into gout[0..3] (p_min, p_max, q_min, q_max;
  // > 0 inside, ft), 1 without a box.
  void BoxRoots(const EBodyPosition& pq, realtype* gout) const {
    gout[0] = has_box ? pq.p_ft - box.p_min_ft : 1.0;
    gout[1] = has_box ? box.p_max_ft - pq.p_ft : 1.0;
    gout[2] = has_box ? pq.q_ft - box.q_min_ft : 1.0;
    gout[3] = has_box ? box.q_max_ft - pq.q_ft : 1.0;
  }
  // λ̇3 / V_p = λ1 sin x3 − λ2 cos x3 (5-2; VV: λ̇3 / x5), the root of λ3's extrema.
  double Lambda3Rate(double x3) const { return lambda1 * std::sin(x3) - lambda2 * std::cos(x3); }
  // d²λ3/dτ² in backward time τ = −t at λ̇3 = 0: g u_p (λ1 cos x3 + λ2 sin x3), < 0 at a
  // maximum (BackwardRun::Lambda3Extremum's curvature).
  double Lambda3Curvature(double gravity_ft_s2, double u_p, double x3) const {
    return gravity_ft_s2 * u_p * (lambda1 * std::cos(x3) + lambda2 * std::sin(x3));
  }
};

// A guard against chattering switches: no optimal trajectory here has this many events.
inline constexpr std::size_t kMaxBackwardEvents = 20000;

// One backward integration from t = 0 to −horizon_s: the trajectory being filled and the
// CVODE step loop both integrators share. `Traj` is Trajectory or VvTrajectory (a
// BasicTrajectory of trajectory.h); `Model` is the integrator's Impl,
// which provides
//   Point MakePoint(double t, const realtype* s) const;   the trajectory point at state s
//   void Record(const Point& pt, Traj* traj) const;       the running maxima (every point)
//   void EnterSingularArc(realtype* s);                   P onto the arc, λ3 := 0 (5-8)
//   void ExitSingularArc(realtype* s, int exit_sign);     P onto the exit bang arc
//   bool pursuer_root_armed;                              read by its root function
// The integrator fills CVODE's state and abstol vectors, calls Start() and Loop(); the
// events particular to its model it handles in Loop's `on_roots`, with the helpers below
// for those the models share. `cv`, `model`, `options`, `run` and `traj` must outlive it.
template <class Traj, class Model>
class BackwardRun {
 public:
  using Point = typename Traj::PointType;

  BackwardRun(CvodeSession& cv, Model& model, const BackwardOptions& options, const RunContext& run,
              Traj& traj)
      : cv_(cv), model_(model), options_(options), run_(run), traj_(traj), t_end_(-options.horizon_s),
        plan_(options.singular_arc, t_end_) {}

  bool done() const { return done_; }

  // The tolerances, CVODE at t = 0 (stopping at the plan's first stop) and the first
  // sample, x(t_f). The state and abstol vectors are filled.
  void Start() {
    model_.pursuer_root_armed = !plan_.planned();
    cv_.SetTolerances(options_.rtol);
    Restart(0.0);
    const double spacing = options_.sample_spacing_s;
    if (spacing > 0.0) traj_.samples.reserve(static_cast<std::size_t>(options_.horizon_s / spacing) + 2);
    AddSample(MakePoint(0.0));
  }

  // Steps (CV_ONE_STEP) until −horizon_s, a requested stop, a failure, a step or event
  // limit or cancellation, with dense samples every sample_spacing_s and a planned
  // singular arc's transitions at its stops; the final point is the last sample.
  // `on_roots(t, found)` handles a root return (found: RootsFound) in the model's order
  // and returns whether an arc changed: CVODE then restarts at t unless done.
  // `chatter` ends the message of the event limit.
  template <class OnRoots>
  void Loop(OnRoots&& on_roots, const char* chatter) {
    AdvancePlan(0.0);
    const double spacing = options_.sample_spacing_s;
    double next_sample = spacing > 0.0 ? -spacing : t_end_ - 1.0;
    while (!done_) {
      if (run_.Cancelled()) {
        Fail(Termination::kCancelled, Status::kCancelled, "cancelled");
        break;
      }
      if (traj_.steps >= options_.max_steps) {
        Fail(Termination::kSolverFailure, Status::kSolverFailure,
             "step limit max_steps = " + std::to_string(options_.max_steps) + " reached at t = " +
                 std::to_string(t_) + " s");
        break;
      }
      // The computation's step allowance: a refused step ends this run as cancelled, and
      // run_.Cancelled() stops what follows it.
      if (run_.steps != nullptr && !run_.steps->Take()) {
        Fail(Termination::kCancelled, Status::kCancelled,
             "the computation's step allowance of " + std::to_string(run_.steps->max_steps()) +
                 " CVODE steps is spent at t = " + std::to_string(t_) + " s");
        break;
      }
      realtype t_ret = t_;
      const int flag = CVode(cv_.cvode(), t_end_, cv_.y(), &t_ret, CV_ONE_STEP);
      ++traj_.steps;
      if (flag < 0) {
        // CVodeGetReturnFlagName returns a malloc'ed string the caller frees.
        char* flag_name = CVodeGetReturnFlagName(flag);
        const std::string name = flag_name ? flag_name : std::to_string(flag);
        std::free(flag_name);
        Fail(Termination::kSolverFailure, Status::kSolverFailure,
             std::string("CVODE failed at t = ") + std::to_string(t_) + " s: " + name +
                 (cv_.last_error().empty() ? "" : " — " + cv_.last_error()));
        break;
      }
      // Dense samples inside the step just taken, on the arc that produced it.
      while (next_sample >= t_ret) {
        CVodeGetDky(cv_.cvode(), next_sample, 0, cv_.y_dense());
        AddSample(model_.MakePoint(next_sample, N_VGetArrayPointer(cv_.y_dense())));
        next_sample -= spacing;
      }
      t_ = t_ret;
      if (flag == CV_ROOT_RETURN) {
        const int* found = cv_.RootsFound();
        if (traj_.events.size() > kMaxBackwardEvents) {
          Fail(Termination::kSolverFailure, Status::kSolverFailure,
               "more than " + std::to_string(kMaxBackwardEvents) + " events: " + chatter);
          break;
        }
        const bool reinit = on_roots(t_, found);
        if (reinit && !done_) Restart(t_);
      } else if (flag == CV_TSTOP_RETURN) {
        if (!AdvancePlan(t_)) Stop(Termination::kHorizon);
      }
      if (t_ <= t_end_ && !done_) Stop(Termination::kHorizon);
      if (!done_ && options_.horizon_s > 0.0) run_.Progress(std::min(1.0, -t_ / options_.horizon_s));
    }
    if (traj_.samples.back().t_s != t_) AddSample(MakePoint(t_));
  }

  // The point at time t on the current state.
  Point MakePoint(double t) const { return model_.MakePoint(t, cv_.state()); }
  void AddSample(const Point& pt) {
    model_.Record(pt, &traj_);
    traj_.samples.push_back(pt);
  }
  void AddEvent(EventKind kind, const Point& pt, int index = 0) {
    model_.Record(pt, &traj_);
    traj_.events.push_back({kind, pt, index});
  }
  // Ends the run with `termination` (status unchanged).
  void Stop(Termination termination) {
    traj_.termination = termination;
    done_ = true;
  }
  void Fail(Termination termination, Status status, const std::string& message) {
    traj_.status = status;
    traj_.message = message;
    Stop(termination);
  }

  // A λ̇3 = 0 root at pt: a maximum of λ3 in backward time where `curvature` = d²λ3/dτ²
  // (τ = −t) < 0, counted for stop_at_lambda3_maximum, else a minimum. After a planned
  // singular arc it re-arms P's switching root; returns whether CVODE must restart.
  bool Lambda3Extremum(const Point& pt, double curvature) {
    if (curvature < 0.0) {
      ++lambda3_maxima_;
      AddEvent(EventKind::kLambda3Maximum, pt, lambda3_maxima_);
      if (options_.stop_at_lambda3_maximum > 0 && lambda3_maxima_ >= options_.stop_at_lambda3_maximum) {
        Stop(Termination::kLambda3Maximum);
      }
    } else {
      AddEvent(EventKind::kLambda3Minimum, pt);
    }
    if (!model_.pursuer_root_armed && plan_.after_arc()) {
      model_.pursuer_root_armed = true;
      return true;
    }
    return false;
  }
  // A q = 0 root at t: counted for stop_at_q_crossing.
  void QCrossing(double t) {
    ++q_crossings_;
    AddEvent(EventKind::kQCrossing, MakePoint(t), q_crossings_);
    if (options_.stop_at_q_crossing > 0 && q_crossings_ >= options_.stop_at_q_crossing) Stop(Termination::kQCrossing);
  }
  // The box roots (box_found: p_min, p_max, q_min, q_max): the box is the analysis
  // domain, so outside it the result has no answer (kOutOfDomain).
  void LeftBox(double t, const int* box_found) {
    static const char* const kSides[] = {"p_min_ft", "p_max_ft", "q_min_ft", "q_max_ft"};
    for (int i = 0; i < 4 && !done_; ++i) {
      if (box_found[i] == 0) continue;
      const Point pt = MakePoint(t);
      Fail(Termination::kLeftBox, Status::kOutOfDomain,
           std::string("the trajectory left the (p, q) domain box through ") + kSides[i] + " at t = " +
               std::to_string(t) + " s (p = " + std::to_string(pt.p_ft) + " ft, q = " + std::to_string(pt.q_ft) +
               " ft)");
    }
  }

 private:
  void Restart(double t0) { cv_.Restart(t0, plan_.NextStop()); }
  // The planned singular arc's transitions due at t; false when none is.
  bool AdvancePlan(double t) {
    auto enter = [&](double t_now) {
      model_.EnterSingularArc(cv_.state());
      AddEvent(EventKind::kSingularArcEnter, MakePoint(t_now));
    };
    auto exit = [&](double t_now) {
      model_.ExitSingularArc(cv_.state(), options_.singular_arc->exit_sign);
      model_.pursuer_root_armed = false;
      AddEvent(EventKind::kSingularArcExit, MakePoint(t_now));
    };
    return plan_.AdvanceAndApply(t, enter, exit, [&](double t_now) { Restart(t_now); });
  }

  CvodeSession& cv_;
  Model& model_;
  const BackwardOptions& options_;
  const RunContext& run_;
  Traj& traj_;
  const double t_end_;
  SingularArcSchedule plan_;
  double t_ = 0.0;
  bool done_ = false;
  int q_crossings_ = 0, lambda3_maxima_ = 0;
};

}  // namespace pkbarrier::detail

#endif  // PKBARRIER_CORE_SRC_CVODE_SESSION_H_
