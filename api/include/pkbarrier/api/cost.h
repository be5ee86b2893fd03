// The cost model of an analysis and the budget it is held to (api/README.md "Budgets and
// the cost model"; the calibration is in bench/RESULTS.md).
//
// EstimateCost predicts, from a resolved request alone (nothing is computed), three figures:
//  - output: the bytes of the compact result document;
//  - memory: the peak bytes the run adds to the process (the numerics' arrays and the
//    document being built and written);
//  - work: the CPU time of the run, in seconds of one core of the reference machine (the
//    machine of bench/RESULTS.md; elsewhere it is a relative figure, not a wall time).
// Each figure comes with the request fields (JSON Pointers) that drive it and the count it
// was made from ("2000 trajectories x (121 samples + 938 events) x 350 B"), and with the
// natural counts behind the work (integration steps, level-set steps and nodes), which the
// runtime guard turns into core's step limits (RunLimits).
//
// The figures are estimates, calibrated on measured runs, not bounds, except where a bound
// is cheap and tight: a level-set solve's time steps use the solver's own step rule (the
// Lax-Friedrichs dissipation bounds on the grid), an upper bound when it converges early;
// a trajectory list counts 4 end points per nu value (the most a nu has). What an estimate
// can miss, the runtime guard catches (RunLimits; server/: a rendered document over the
// output budget is not kept).
//
// Validation refuses a request whose prediction passes its Budget (validation.h
// AdmitAnalysisRequest): a refusal is an OverBudget, rendered as the over-budget problem
// document (HTTP 413 for the output, 422 for memory and work; the CLI exits 2).
//
// Plain values and pure functions: thread-safe.
#ifndef PKBARRIER_API_COST_H_
#define PKBARRIER_API_COST_H_

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "pkbarrier/api/resolved_analysis.h"

namespace pkbarrier::api {

enum class Resource { kOutput, kMemory, kWork };
const char* ResourceToString(Resource resource);  // "output", "memory", "work"
// "bytes" for output and memory, "cpu_seconds" for work.
const char* ResourceUnit(Resource resource);

// One predicted figure: bytes (output, memory) or reference CPU-seconds (work).
struct Estimate {
  double value = 0.0;
  // The request fields that drive it, as JSON Pointers, the most influential first.
  std::vector<std::string> fields;
  // How it was counted, for the refusal's text.
  std::string basis;
};

struct Cost {
  Estimate output, memory, work;
  // The counts behind `work`, for the runtime guard (RunLimits):
  double trajectories = 0.0;       // integrated trajectories (every integrating kind)
  double integration_steps = 0.0;  // CVODE steps, all of them (0 for the level-set kinds)
  double level_set_nodes = 0.0;    // grid nodes of the level-set solve (0 without one)
  double level_set_steps = 0.0;    // its time steps (to the horizon)
  double level_set_stages = 0.0;   // its Runge-Kutta stages per step
  // Bytes the resolved request itself holds while it waits and runs (its structs and its
  // canonical form): what a batch keeps per item.
  double request_bytes = 0.0;

  const Estimate& Of(Resource resource) const;
};

// What one request (and one batch) may cost. The defaults (documented in api/README.md and
// `pkbarrier serve --help`) accept every example, test and golden request of the project
// with a wide margin and refuse the pathological ones (bench/RESULTS.md lists both).
struct Budget {
  // Bytes of one compact result document (the server: --max-result-mb). 64 MB: a quarter
  // of the default result cache; the largest documented request (a 4,000,000-node
  // capture_region with base64 values) needs about 30 MB.
  double max_output_bytes = 64e6;
  // Peak bytes one run may add to the process (--max-memory-mb). 2 GB: the 4,000,000-node
  // level-set grid needs about 0.6 GB; a worker pool of N workers may use N times this.
  double max_memory_bytes = 2e9;
  // Reference CPU-seconds of one run (--max-work-s). 3600: twelve times the default deadline
  // of 300 s on one core (the level-set solves use every core); the default VV
  // capture_region needs about 250.
  double max_work_s = 3600.0;
  // The same for a batch, summed over its items (--max-batch-result-mb, --max-batch-work-s,
  // and max_memory_bytes for the requests the batch keeps while it runs): a batch's results
  // are kept together, and its work queues ahead of later requests.
  double max_batch_output_bytes = 256e6;
  double max_batch_work_s = 36000.0;

  // The limit for `resource` of one request (batch = false) or of a batch.
  double Limit(Resource resource, bool batch = false) const;
  // No limits at all (every figure infinite).
  static Budget Unlimited();
};

// A prediction (or, at run time, a measurement) past its budget.
struct OverBudget {
  Resource resource = Resource::kWork;
  double figure = 0.0;  // the predicted (or measured) value
  double budget = 0.0;  // the limit it passed
  bool measured = false;  // a runtime figure: the run passed its budget and was ended
  bool batch = false;     // a batch's sum against the batch budget
  std::vector<std::string> fields;  // as Estimate::fields (a batch item's prefixed /items/N)
  std::string basis;
  // "the predicted work 5.1e+04 CPU-seconds exceeds the budget of 3600 (driven by
  // /scheme/cfl, /horizon_s, /grid: 1e+06 steps x 902,360 nodes x 3 stages)".
  std::string Detail() const;
};

// A figure as the refusals write it: three significant digits ("3.6e+03", "0.001").
std::string FigureText(double v);

// The predicted cost of running `analysis` (cheap: at most a few milliseconds, for the
// level-set rate on the largest grids).
Cost EstimateCost(const ResolvedAnalysis& analysis);
// The first figure of `cost` over `budget` (output, then memory, then work), or nothing.
std::optional<OverBudget> CheckBudget(const Cost& cost, const Budget& budget);

// The limits a run is held to, from its cost and its budget (the runtime guard): the work
// budget as core's step limits (LevelSetOptions::max_steps, and the CVODE steps of every
// integrating kind — trajectories, dispersal, partition — as one StepAllowance shared by
// all the run's integrations, core run_context.h), where they are smaller than the
// request's own, and the output budget as a meter on the document of a trajectory list and
// on a level-set isosurface before it is written. A run
// that meets one of them ends with an OverBudget (measured), and its document is not a
// result. Unlimited() never stops a run.
struct RunLimits {
  Budget budget = Budget::Unlimited();
  Cost cost;  // the prediction (its fields name what drives a figure)
  // CVODE steps over all the run's integrations (every integrating kind), and their
  // reference cost.
  double max_integration_steps = std::numeric_limits<double>::infinity();
  double integration_step_s = 0.0;
  // The predicted work besides those steps (end-point searches, …): reference CPU-seconds.
  // The measured work of a run the allowance ended is this plus its steps' cost.
  double other_work_s = 0.0;
  // Time steps of a level-set solve, and the reference cost of one.
  double max_level_set_steps = std::numeric_limits<double>::infinity();
  double level_set_step_s = 0.0;

  static RunLimits For(const ResolvedAnalysis& analysis, const Budget& budget);
  static RunLimits Unlimited() { return {}; }
  // The measured over-budget of `resource` at `figure` (fields and basis from the cost).
  OverBudget Exceeded(Resource resource, double figure, std::string basis) const;
};

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_COST_H_
