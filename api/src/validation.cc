// Validation of analysis requests (validation.h): the kind, the game (read, then resolved
// once into its GameModel), the kind's own fields, the model's checks of the whole request.
#include "pkbarrier/api/validation.h"

#include <set>
#include <utility>

#include "pkbarrier/api/game_model.h"
#include "readers.h"

namespace pkbarrier::api {

using nlohmann::json;
using namespace request_reader;

ValidationResult ValidateAnalysisRequest(const json& doc) {
  std::vector<Violation> violations;
  Checker c(&violations);
  if (!doc.is_object()) {
    c.Add("", "the request must be a JSON object", doc.is_structured() ? json(nullptr) : doc);
    return MakeUnexpected(std::move(violations));
  }
  AnalysisRequest r;
  Object top(doc, "", &c);
  bool kind_known = false;
  const json* kv = top.Get("kind");
  if (!kv) {
    c.Add("/kind", "is required (one of: endpoints, trajectories, dispersal, partition, capture_region, simulate)");
  } else if (kv->is_string() && StringToAnalysisKind(kv->get<std::string>(), &r.kind)) {
    kind_known = true;
  } else {
    c.Add("/kind", "must be one of: endpoints, trajectories, dispersal, partition, capture_region, simulate", *kv);
  }
  const readers::GameReadState game_state = readers::ReadGame(top, r.kind, kind_known, &r.game);
  // The one resolution of the game: the rules that need the aircraft (speed domains,
  // speed axes, end speeds) read it from here on.
  const readers::GameResolution resolution = readers::ResolveGame(c, doc, r.game, game_state, r.kind, kind_known);
  const std::shared_ptr<const GameModel>& model = resolution.model;
  const readers::SpeedDomains* domains = resolution.domains ? &*resolution.domains : nullptr;
  readers::ReadIntegration(top, r.kind, kind_known, &r.integration);
  const BackwardOptions& in = r.integration;
  if (!kind_known) {
    // The kind-specific fields cannot be checked without a kind; do not call them unknown.
    for (const std::string& key : readers::KindKeys()) top.Skip(key);
  } else {
    switch (r.kind) {
      case AnalysisKind::kEndpoints:
        readers::ReadEndpoints(top, r.game, game_state.all, &r.endpoints);
        break;
      case AnalysisKind::kTrajectories:
        readers::CheckSampleSpacing(c, doc, in.sample_spacing_s, in.horizon_s, "integration.horizon_s");
        readers::ReadTrajectories(top, doc, in, &r.trajectories);
        break;
      case AnalysisKind::kDispersal:
      case AnalysisKind::kPartition: {
        readers::ReadSearch(top, r.game.model, &r.search);
        if (r.kind == AnalysisKind::kPartition) readers::ReadBand(top, r.game, model ? domains : nullptr, &r.band);
        // The reported x_DS trajectories run for up to 2·search.horizon_s + max_dwell_s.
        readers::CheckSampleSpacing(c, doc, in.sample_spacing_s, 2.0 * r.search.search_horizon_s + r.search.max_dwell_s,
                                    "2 * search.horizon_s + search.max_dwell_s");
        break;
      }
      case AnalysisKind::kCaptureRegion:
        readers::ReadCaptureRegion(top, r.game, domains, model != nullptr, &r.capture_region);
        break;
      case AnalysisKind::kSimulate:
        readers::ReadSimulate(top, r.game, domains, model != nullptr, &r.simulate);
        break;
    }
    std::set<std::string> noted = readers::KindKeys();
    noted.insert("integration");
    top.RejectUnknown(std::string("not used by kind ") + AnalysisKindToString(r.kind), noted);
  }
  if (c.total() == 0 && model) {
    for (Violation& v : model->CheckRequest(r)) c.Add(std::move(v.field), std::move(v.rule), std::move(v.value));
  }
  if (!model && c.total() == 0) c.Add("/game", "is not usable");  // (every path above reports why)
  if (c.total() > 0) {
    c.Finish();
    return MakeUnexpected(std::move(violations));
  }
  return std::shared_ptr<const ResolvedAnalysis>(std::make_shared<ResolvedAnalysis>(std::move(r), model));
}

ValidationResult ParseAnalysisRequest(std::string_view body, const Limits& limits) {
  auto doc = ParseJsonDocument(body, limits);
  if (!doc) return MakeUnexpected(doc.error());
  return ValidateAnalysisRequest(doc.value());
}

AdmissionResult AdmitAnalysisRequest(const json& document, const Budget& budget) {
  auto request = ValidateAnalysisRequest(document);
  if (!request) return MakeUnexpected(Refusal{std::move(request.error()), std::nullopt});
  if (auto over = CheckBudget(EstimateCost(*request.value()), budget)) return MakeUnexpected(Refusal{{}, std::move(over)});
  return std::move(request.value());
}

AdmissionResult AdmitAnalysisRequest(std::string_view body, const Limits& limits, const Budget& budget) {
  auto doc = ParseJsonDocument(body, limits);
  if (!doc) return MakeUnexpected(Refusal{std::move(doc.error()), std::nullopt});
  return AdmitAnalysisRequest(doc.value(), budget);
}

}  // namespace pkbarrier::api
