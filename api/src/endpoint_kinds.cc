// Kinds endpoints and trajectories: one method for every game model (kinds.h).
#include <algorithm>
#include <cstdio>
#include <string>

#include "kinds.h"
#include "result_json.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;

json EnvelopeJson(const EndPointEnvelope& e) {
  json j = {{"defined", e.defined}};
  if (e.defined) {
    j["theta_min_rad"] = N(e.theta_min_rad, "envelope.theta_min_rad");
    j["theta_max_rad"] = N(e.theta_max_rad, "envelope.theta_max_rad");
  }
  return j;
}

json LociJson(const std::vector<EndPointLocus>& loci) {
  json lj = json::array();
  for (const EndPointLocus& locus : loci) {
    json pts = json::array();
    for (const EndPointLocusPoint& p : locus.points) {
      pts.push_back({{"contour_semi_minor_ft", N(p.semi_minor_ft, "loci.contour_semi_minor_ft")},
                     {"pk", N(p.pk, "loci.pk")},
                     {"branch", p.branch},
                     {"x1_ft", N(p.x[0], "loci.x1_ft")},
                     {"x2_ft", N(p.x[1], "loci.x2_ft")},
                     {"spurious", p.spurious}});
    }
    lj.push_back({{"nu", N(locus.nu, "loci.nu")}, {"half_plane", HalfPlaneToString(locus.half_plane)}, {"points", pts}});
  }
  return lj;
}

}  // namespace

Outcome RunEndpoints(const AnalysisRequest& r, const CvGame& game, const RunContext& run,
                     const AnalysisIntermediates& given, AnalysisIntermediates* produced, json* out) {
  const EndPointOptions& options = r.endpoints.options;
  const std::vector<double> nus = r.endpoints.nu.Values();
  const double split = r.endpoints.has_loci ? 0.5 : 1.0;
  std::shared_ptr<const EndPointSet> shared = given.end_points;
  if (!shared) shared = std::make_shared<const EndPointSet>(FindEndPoints(game, nus, options, run.Within(0.0, split)));
  if (produced && shared->status != Status::kCancelled) produced->end_points = shared;
  const EndPointSet& set = *shared;
  json points = json::array();
  for (const EndPoint& ep : set.points) points.push_back(EndPointJson(game, ep));
  (*out)["end_points"] = points;
  json without = json::array();
  for (double nu : set.nus_without_root) without.push_back(N(nu, "nus_without_root"));
  (*out)["nus_without_root"] = without;
  (*out)["envelope"] = {{"upper", EnvelopeJson(set.upper_envelope)}, {"lower", EnvelopeJson(set.lower_envelope)}};
  if (!r.endpoints.has_loci || set.status == Status::kCancelled) return {set.status, set.message};

  std::vector<double> contours = r.endpoints.loci.Values();
  if (r.endpoints.loci_by_pk) {
    for (double& c : contours) c = SemiMinorFromPk(game.target.model, c);
  }
  const std::vector<EndPointLocus> loci = EndPointLoci(game, nus, contours, options, run.Within(split, 1.0));
  if (run.Cancelled()) return {Status::kCancelled, "cancelled"};
  (*out)["loci"] = LociJson(loci);
  return {set.status, set.message};
}

Outcome RunTrajectoryList(const AnalysisRequest& r, const CvGame& game, const TrajectoryIntegrator& integrate,
                          const RunLimits& limits, const RunContext& run, json* out) {
  const TrajectoriesRequest& t = r.trajectories;
  const EndPointOptions ep_options;
  BackwardOptions options = r.integration;
  options.stop_at_q_crossing = t.stop_q_crossing;
  options.box = t.box;

  // The work list: an end point each, or the reason it has none.
  struct Item {
    EndPointSelector requested;
    bool found = false;
    EndPoint end_point;
  };
  std::vector<Item> items;
  std::string list_message;
  if (t.by_end_point) {
    for (const EndPointSelector& s : t.end_points) {
      Item item;
      item.requested = s;
      for (EndPoint& ep : EndPointsForNu(game, s.half_plane, s.nu, ep_options)) {
        if (ep.branch != s.branch) continue;
        ClassifyEndPoint(game, ep_options, &ep);
        item.end_point = ep;
        item.found = true;
      }
      items.push_back(item);
    }
  } else {
    const EndPointSet set = FindEndPoints(game, t.nu.Values(), ep_options, run.Within(0.0, 0.1));
    if (set.status != Status::kOk) {
      (*out)["trajectories"] = json::array();
      (*out)["trajectories_omitted"] = 0;
      return {set.status, set.message};
    }
    list_message = set.message;
    for (const EndPoint& ep : set.points) items.push_back({{ep.nu, ep.half_plane, ep.branch}, true, ep});
  }
  std::size_t omitted = 0;
  if (items.size() > static_cast<std::size_t>(kMaxTrajectories)) {
    omitted = items.size() - static_cast<std::size_t>(kMaxTrajectories);
    items.resize(static_cast<std::size_t>(kMaxTrajectories));
  }

  json trajectories = json::array();
  Status overall = Status::kOk;
  std::string overall_message;
  std::size_t failed = 0;
  // The runtime guard of the output budget: the compact bytes so far (the work budget's
  // CVODE steps are metered by the run's StepAllowance, analysis.cc).
  double bytes = 0.0;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const Item& item = items[i];
    json tj;
    Status status = Status::kOk;
    if (!item.found) {
      status = Status::kNoSolution;
      tj = {{"status", StatusToString(status)},
            {"message", "no end point with branch " + std::to_string(item.requested.branch) + " for nu = " +
                            std::to_string(item.requested.nu) + " in the " +
                            HalfPlaneToString(item.requested.half_plane) + " half plane"}};
    } else {
      if (run.Cancelled()) {
        overall = Status::kCancelled;
        overall_message = "cancelled after " + std::to_string(i) + " of " + std::to_string(items.size()) + " trajectories";
        break;
      }
      const double n = static_cast<double>(items.size());
      const RunContext sub =
          run.Within(0.1 + 0.9 * static_cast<double>(i) / n, 0.1 + 0.9 * static_cast<double>(i + 1) / n);
      IntegratedTrajectory integrated = integrate(item.end_point, options, sub);
      status = integrated.status;
      tj = std::move(integrated.document);
      tj["end_point"] = EndPointJson(game, item.end_point);
    }
    tj["requested"] = {{"nu", N(item.requested.nu, "requested.nu")},
                       {"half_plane", HalfPlaneToString(item.requested.half_plane)},
                       {"branch", item.requested.branch}};
    if (status != Status::kOk) {
      if (failed == 0) {
        overall = status;
        overall_message = tj["message"].get<std::string>();
      }
      ++failed;
    }
    bytes += static_cast<double>(tj.dump().size()) + 1.0;
    if (bytes > limits.budget.max_output_bytes) {
      return Outcome::Over(limits.Exceeded(Resource::kOutput, bytes,
                                      "the first " + std::to_string(i + 1) + " of " + std::to_string(items.size()) +
                                          " trajectories' JSON"));
    }
    trajectories.push_back(std::move(tj));
    run.Progress(0.1 + 0.9 * static_cast<double>(i + 1) / static_cast<double>(items.size()));
  }
  if (failed > 0 && overall != Status::kCancelled) {
    overall_message = std::to_string(failed) + " of " + std::to_string(items.size()) +
                      " trajectories did not complete; the first: " + overall_message;
  }
  std::string message = overall != Status::kOk ? overall_message : list_message;
  if (omitted > 0) {
    message += std::string(message.empty() ? "" : "; ") + std::to_string(omitted) + " end points beyond the limit of " +
               std::to_string(kMaxTrajectories) + " trajectories were not integrated (see trajectories_omitted)";
  }
  (*out)["trajectories"] = std::move(trajectories);
  (*out)["trajectories_omitted"] = omitted;
  return {overall, message};
}

}  // namespace pkbarrier::api
