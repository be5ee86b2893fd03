// Private to core: the CVODE machinery the CV and VV backward integrators share
// (backward.cc, vv_backward.cc): one SUNContext with an Adams–Moulton CVODE instance and
// its fixed-point nonlinear solver, the state, dense-output and tolerance vectors, the
// error handler, lean serial N_Vector operations, and the schedule of a planned
// singular arc (SPEC §4: enter at t_s, dwell Δ, exit).
//
// Thread-safety: a CvodeSession is used by one thread at a time (it is an integrator's
// workspace); SingularArcSchedule is a plain value.
#ifndef PKBARRIER_CORE_SRC_CVODE_SESSION_H_
#define PKBARRIER_CORE_SRC_CVODE_SESSION_H_

#include <optional>
#include <string>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "pkbarrier/backward.h"  // SingularArcPlan
#include "pkbarrier/run_context.h"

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

}  // namespace pkbarrier::detail

#endif  // PKBARRIER_CORE_SRC_CVODE_SESSION_H_
