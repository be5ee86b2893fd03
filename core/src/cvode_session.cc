#include "cvode_session.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace pkbarrier::detail {
namespace {

// Lean versions of the serial N_Vector operations CVODE's Adams stepper calls most
// (its predictor alone makes q(q+1)/2 N_VLinearSum calls a step). The generic serial
// versions branch on special cases before their loop, which dominates at length ≤ 16.
// Same arithmetic: results are identical to the serial ones up to operation order.
// Installed on the template vector before CVodeInit, so every clone CVODE makes inherits them.
namespace lean {
inline realtype* Data(N_Vector v) { return NV_DATA_S(v); }
inline sunindextype Length(N_Vector v) { return NV_LENGTH_S(v); }

void LinearSum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z) {
  const realtype *xd = Data(x), *yd = Data(y);
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Length(z); i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}
void Scale(realtype c, N_Vector x, N_Vector z) {
  const realtype* xd = Data(x);
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Length(z); i < n; ++i) zd[i] = c * xd[i];
}
realtype WrmsNorm(N_Vector x, N_Vector w) {
  const realtype *xd = Data(x), *wd = Data(w);
  realtype sum = 0.0;
  const sunindextype n = Length(x);
  for (sunindextype i = 0; i < n; ++i) sum += (xd[i] * wd[i]) * (xd[i] * wd[i]);
  return std::sqrt(sum / static_cast<realtype>(n));
}
int LinearCombination(int nvec, realtype* c, N_Vector* x, N_Vector z) {
  realtype* zd = Data(z);
  const sunindextype n = Length(z);
  // z may alias x[0] (CVODE relies on it): accumulate into a local copy first.
  realtype acc[kMaxLeanVectorLength];
  if (n > kMaxLeanVectorLength) return -1;
  for (sunindextype i = 0; i < n; ++i) acc[i] = c[0] * Data(x[0])[i];
  for (int k = 1; k < nvec; ++k) {
    const realtype* xd = Data(x[k]);
    for (sunindextype i = 0; i < n; ++i) acc[i] += c[k] * xd[i];
  }
  for (sunindextype i = 0; i < n; ++i) zd[i] = acc[i];
  return 0;
}
int ScaleAddMulti(int nvec, realtype* a, N_Vector x, N_Vector* y, N_Vector* z) {
  const realtype* xd = Data(x);
  const sunindextype n = Length(x);
  for (int k = 0; k < nvec; ++k) {
    const realtype* yd = Data(y[k]);
    realtype* zd = Data(z[k]);
    for (sunindextype i = 0; i < n; ++i) zd[i] = a[k] * xd[i] + yd[i];
  }
  return 0;
}
void Const(realtype c, N_Vector z) {
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Length(z); i < n; ++i) zd[i] = c;
}
void Prod(N_Vector x, N_Vector y, N_Vector z) {
  const realtype *xd = Data(x), *yd = Data(y);
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Length(z); i < n; ++i) zd[i] = xd[i] * yd[i];
}
void Abs(N_Vector x, N_Vector z) {
  const realtype* xd = Data(x);
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Length(z); i < n; ++i) zd[i] = std::abs(xd[i]);
}
void Inv(N_Vector x, N_Vector z) {
  const realtype* xd = Data(x);
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Length(z); i < n; ++i) zd[i] = 1.0 / xd[i];
}
void AddConst(N_Vector x, realtype b, N_Vector z) {
  const realtype* xd = Data(x);
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Length(z); i < n; ++i) zd[i] = xd[i] + b;
}

void Install(N_Vector v) {
  v->ops->nvconst = Const;
  v->ops->nvprod = Prod;
  v->ops->nvabs = Abs;
  v->ops->nvinv = Inv;
  v->ops->nvaddconst = AddConst;
  v->ops->nvlinearsum = LinearSum;
  v->ops->nvscale = Scale;
  v->ops->nvwrmsnorm = WrmsNorm;
  v->ops->nvlinearcombination = LinearCombination;
  v->ops->nvscaleaddmulti = ScaleAddMulti;
}
}  // namespace lean

}  // namespace

CvodeSession::CvodeSession(int dim, int num_roots, CVRhsFn rhs, CVRootFn roots, void* user_data)
    : roots_found_(static_cast<std::size_t>(std::max(num_roots, 0)), 0) {
  if (dim < 1 || dim > kMaxLeanVectorLength) throw std::runtime_error("CvodeSession: unsupported state length");
  if (SUNContext_Create(nullptr, &context_) != 0) throw std::runtime_error("SUNContext_Create failed");
  y_ = N_VNew_Serial(dim, context_);
  if (y_) lean::Install(y_);
  y_dense_ = y_ ? N_VClone(y_) : nullptr;
  abstol_ = y_ ? N_VClone(y_) : nullptr;
  if (y_) N_VConst(0.0, y_);
  cvode_ = CVodeCreate(CV_ADAMS, context_);
  if (!y_ || !y_dense_ || !abstol_ || !cvode_) {
    Free();
    throw std::runtime_error("CVODE allocation failed");
  }
  if (CVodeInit(cvode_, rhs, 0.0, y_) != CV_SUCCESS) {
    Free();
    throw std::runtime_error("CVodeInit failed");
  }
  solver_ = SUNNonlinSol_FixedPoint(y_, 0, context_);
  CVodeSetNonlinearSolver(cvode_, solver_);
  CVodeRootInit(cvode_, num_roots, roots);
  CVodeSetUserData(cvode_, user_data);
  CVodeSetErrHandlerFn(cvode_, &CvodeSession::ErrorHandler, this);
}

CvodeSession::~CvodeSession() { Free(); }

void CvodeSession::Free() {
  if (cvode_) CVodeFree(&cvode_);
  if (solver_) SUNNonlinSolFree(solver_);
  if (abstol_) N_VDestroy(abstol_);
  if (y_dense_) N_VDestroy(y_dense_);
  if (y_) N_VDestroy(y_);
  if (context_) SUNContext_Free(&context_);
  cvode_ = nullptr;
  solver_ = nullptr;
  abstol_ = y_dense_ = y_ = nullptr;
  context_ = nullptr;
}

void CvodeSession::Begin(const RunContext& run) {
  run_ = &run;
  last_error_.clear();
}

void CvodeSession::SetTolerances(double rtol) {
  CVodeSVtolerances(cvode_, rtol, abstol_);
  CVodeSetMaxStep(cvode_, 0.0);  // no limit
}

void CvodeSession::Restart(double t0, double t_stop) {
  CVodeReInit(cvode_, t0, y_);
  CVodeSetStopTime(cvode_, t_stop);
}

const int* CvodeSession::RootsFound() {
  CVodeGetRootInfo(cvode_, roots_found_.data());
  return roots_found_.data();
}

void CvodeSession::ErrorHandler(int code, const char* module, const char* function, char* msg, void* user) {
  CvodeSession* self = static_cast<CvodeSession*>(user);
  std::ostringstream os;
  os << module << "." << function << " (" << code << "): " << msg;
  self->last_error_ = os.str();
  if (self->run_) self->run_->Diagnostic(self->last_error_);
}

SingularArcSchedule::SingularArcSchedule(const std::optional<SingularArcPlan>& plan, double t_end)
    : planned_(plan.has_value()), t_end_(t_end), t_enter_(t_end), t_exit_(t_end) {
  if (plan) {
    t_enter_ = std::max(plan->enter_time_s, t_end);
    t_exit_ = std::max(plan->enter_time_s - plan->dwell_s, t_end);
    stage_ = 0;
  }
}

double SingularArcSchedule::NextStop() const {
  if (stage_ == 0) return t_enter_;
  if (stage_ == 1) return t_exit_;
  return t_end_;
}

bool SingularArcSchedule::Advance(double t, bool* enter, bool* exit) {
  *enter = *exit = false;
  if (stage_ == 0 && t <= t_enter_ && t_enter_ > t_end_) {
    stage_ = 1;
    *enter = true;
    if (t_exit_ >= t) {
      stage_ = 2;
      *exit = true;
    }
    return true;
  }
  if (stage_ == 1 && t <= t_exit_ && t_exit_ > t_end_) {
    stage_ = 2;
    *exit = true;
    return true;
  }
  return false;
}

}  // namespace pkbarrier::detail
