#include "analysis_service.h"

#include "pkbarrier/api/analysis.h"
#include "pkbarrier/api/cost.h"
#include "pkbarrier/api/json_output.h"
#include "pkbarrier/api/problem.h"
#include "pkbarrier/api/version.h"

namespace pkbarrier::server {
namespace {

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// The cost model's prediction of `analysis`'s result bytes (at least 1 kB: a document's
// envelope), what the cache reserves for it while it is in flight.
std::size_t PredictedResultBytes(const api::ResolvedAnalysis& analysis) {
  const double bytes = api::EstimateCost(analysis).output.value;
  if (!(bytes > 1e3)) return 1000;
  return bytes >= 1e15 ? std::size_t{1000000000000000} : static_cast<std::size_t>(bytes);
}

}  // namespace

AnalysisService::AnalysisService(ServiceOptions options, Metrics* metrics, std::unique_ptr<JobQueue> queue,
                                 std::unique_ptr<OperationStore> store, std::unique_ptr<ResultCache> cache)
    : options_(std::move(options)),
      metrics_(metrics),
      queue_(std::move(queue)),
      store_(std::move(store)),
      cache_(std::move(cache)) {
  RunStart();  // the run's start time, which ids carry
  // Production reuses cached intermediates (api::RunAnalysisWith); an injected function
  // (tests) runs as given, without them.
  if (options_.analyze) {
    analyze_with_ = [f = options_.analyze](const api::ResolvedAnalysis& a, const RunContext& run,
                                           const api::AnalysisIntermediates&, api::AnalysisIntermediates*) {
      return f(a, run);
    };
  } else {
    analyze_with_ = [budget = options_.budget](const api::ResolvedAnalysis& a, const RunContext& run,
                                               const api::AnalysisIntermediates& given,
                                               api::AnalysisIntermediates* produced) {
      return api::RunAnalysisWith(a, run, given, produced, budget);
    };
  }
  if (clustered()) {
    // With the distributed store the workers take jobs from Redis (none: an API-only process).
    for (int i = 0; i < options_.workers; ++i) workers_.emplace_back([this] { ClusterWorkerLoop(); });
    StartClusterEvents();
    lease_keeper_ = std::thread([this] { LeaseKeeperLoop(); });
  } else {
    for (int i = 0; i < std::max(1, options_.workers); ++i) workers_.emplace_back([this] { WorkerLoop(); });
  }
  watchdog_ = std::thread([this] { WatchdogLoop(); });
}

AnalysisService::~AnalysisService() { Shutdown(Clock::duration::zero()); }

std::shared_ptr<Operation> AnalysisService::NewOperationLocked(const Analysis& analysis,
                                                               const std::string& request_id,
                                                               const std::string& owner, bool* joined) {
  std::shared_ptr<Computation> computation;
  auto it = inflight_.find(analysis->hash());
  // A computation that is done, or being cancelled, is not joined: a new one starts.
  *joined = it != inflight_.end() && it->second->TryAttach();
  const std::string id = NewResourceId();
  if (*joined) {
    computation = it->second;
  } else {
    computation = std::make_shared<Computation>(id, analysis, request_id);
    computation->TryAttach();
  }
  auto op = std::make_shared<Operation>(id, ++sequence_, computation, request_id, owner);
  store_->Put(op);
  return op;
}

void AnalysisService::ForgetLocked(const std::vector<std::shared_ptr<Operation>>& created) {
  for (const auto& op : created) store_->Erase(op->id());
}

bool AnalysisService::RoomForResultsLocked(std::size_t predicted, ResultRoom* room) const {
  const std::size_t held = cache_->HeldBytes();
  const std::size_t limit = cache_->HeldLimitBytes();
  if (held + reserved_bytes_ == 0 || held + reserved_bytes_ + predicted <= limit) return true;
  if (room != nullptr) *room = {held, reserved_bytes_, predicted, limit, options_.cache_bytes};
  return false;
}

void AnalysisService::ReserveLocked(const Computation& computation, std::size_t predicted) {
  reserved_[computation.id()] = predicted;
  reserved_bytes_ += predicted;
}

bool AnalysisService::JournalAcceptedLocked(const Operation& op) {
  if (options_.journal == nullptr) return true;
  try {
    options_.journal->Accepted(op);
    return true;
  } catch (const store::StoreError& e) {
    options_.logger->error(nlohmann::json{{"event", "store_write_failed"}, {"operation", op.id()},
                                          {"kind", store::StoreErrorKindToString(e.kind())}, {"error", e.what()}}
                               .dump());
    return false;
  }
}

void AnalysisService::JournalForgetLocked(const std::vector<std::shared_ptr<Operation>>& created) {
  if (options_.journal == nullptr) return;
  for (const auto& op : created) options_.journal->Forget(*op);
}

void AnalysisService::JournalChanged(const Computation& computation) {
  if (clustered()) return PublishClusterState(computation);
  if (options_.journal == nullptr) return;
  try {
    options_.journal->ComputationChanged(computation);
  } catch (const store::StoreError& e) {
    options_.logger->error(nlohmann::json{{"event", "store_write_failed"}, {"computation", computation.id()},
                                          {"error", e.what()}}
                               .dump());
  }
}

void AnalysisService::JournalChanged(const Operation& op) {
  if (options_.journal == nullptr) return;
  try {
    options_.journal->OperationChanged(op);
  } catch (const store::StoreError& e) {
    options_.logger->error(
        nlohmann::json{{"event", "store_write_failed"}, {"operation", op.id()}, {"error", e.what()}}.dump());
  }
}

AnalysisService::Recovered AnalysisService::RecoverOperations() {
  Recovered out;
  if (options_.journal == nullptr) return out;
  store::OperationJournal::Recovery r = options_.journal->Recover();
  std::vector<std::string> ids;
  {
    std::lock_guard<std::mutex> lock(mu_);
    sequence_ = std::max(sequence_, r.max_sequence);
    for (const auto& op : r.operations) store_->Put(op);
    for (const auto& c : r.to_queue) {
      computations_[c->id()] = c;
      inflight_[c->result_hash()] = c;
      ReserveLocked(*c, PredictedResultBytes(c->analysis()));
      ids.push_back(c->id());
    }
  }
  if (!ids.empty()) queue_->Requeue(ids);
  out.operations = r.operations.size();
  out.requeued = ids.size();
  out.dropped = std::move(r.dropped);
  options_.logger->info(nlohmann::json{{"event", "operations_recovered"}, {"operations", out.operations},
                                       {"computations_requeued", out.requeued}, {"dropped", out.dropped}}
                            .dump());
  return out;
}

SubmitOutcome AnalysisService::Submit(const Analysis& analysis, const std::string& request_id,
                                      const std::string& owner) {
  SubmitOutcome out;
  out.hash = analysis->hash();
  if (draining_) {
    out.kind = SubmitOutcome::Kind::kDraining;
    return out;
  }
  if (clustered()) return SubmitToCluster(analysis, request_id, owner);
  if ((out.cached = cache_->Get(out.hash))) {
    out.kind = SubmitOutcome::Kind::kCached;
    cache_->Read(out.hash);  // the answer carries the result: its first read
    return out;
  }
  if (cache_->CannotStore()) {
    out.kind = SubmitOutcome::Kind::kStoreUnavailable;
    return out;
  }
  const std::size_t predicted = PredictedResultBytes(*analysis);
  std::lock_guard<std::mutex> lock(mu_);
  bool joined = false;
  auto op = NewOperationLocked(analysis, request_id, owner, &joined);
  const std::shared_ptr<Computation>& computation = op->computation();
  if (!JournalAcceptedLocked(*op)) {
    if (joined) op->Cancel();  // detach it from the computation in flight (others want it)
    ForgetLocked({op});
    out.kind = SubmitOutcome::Kind::kStoreUnavailable;
    return out;
  }
  if (joined) {
    out.kind = SubmitOutcome::Kind::kJoined;
    out.op = op;
    metrics_->CountSingleFlightJoin();
    options_.logger->info(nlohmann::json{{"event", "operation_joined"}, {"operation", op->id()},
                                         {"computation", computation->id()}, {"request_id", request_id}}
                              .dump());
    return out;
  }
  if (!RoomForResultsLocked(predicted, &out.room)) {
    JournalForgetLocked({op});
    ForgetLocked({op});
    out.kind = SubmitOutcome::Kind::kResultsUnfetched;
    return out;
  }
  if (!queue_->TryPush({computation->id()})) {
    JournalForgetLocked({op});
    ForgetLocked({op});
    out.kind = draining_ ? SubmitOutcome::Kind::kDraining : SubmitOutcome::Kind::kQueueFull;
    return out;
  }
  ReserveLocked(*computation, predicted);
  computations_[computation->id()] = computation;
  inflight_[out.hash] = computation;
  out.kind = SubmitOutcome::Kind::kQueued;
  out.op = op;
  options_.logger->info(nlohmann::json{{"event", "operation_queued"}, {"operation", op->id()},
                                       {"kind", op->kind()}, {"result_hash", out.hash}, {"request_id", request_id}}
                            .dump());
  return out;
}

std::shared_ptr<Batch> AnalysisService::SubmitBatch(const std::vector<Analysis>& requests,
                                                    const std::string& request_id, SubmitOutcome::Kind* refused,
                                                    ResultRoom* room, const std::string& owner,
                                                    const api::BatchParameters& parameters) {
  if (draining_) {
    *refused = SubmitOutcome::Kind::kDraining;
    return nullptr;
  }
  if (clustered()) return SubmitBatchToCluster(requests, request_id, refused, owner, parameters);
  auto batch = std::make_shared<Batch>();
  batch->id = NewResourceId();
  batch->owner = owner;
  batch->create_time = WallClock::now();
  batch->sweep_pointers = parameters.pointers;
  std::vector<std::size_t> predicted(requests.size());  // computed here, outside the lock
  for (std::size_t i = 0; i < requests.size(); ++i) {
    if (!cache_->Peek(requests[i]->hash())) predicted[i] = PredictedResultBytes(*requests[i]);
  }
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::shared_ptr<Operation>> created;
  std::vector<std::shared_ptr<Computation>> started;  // new computations, to queue
  std::vector<std::size_t> started_bytes;             // their predicted results
  std::size_t joins = 0, new_bytes = 0;
  for (std::size_t i = 0; i < requests.size(); ++i) {
    const Analysis& request = requests[i];
    BatchItem item;
    item.hash = request->hash();
    if (i < parameters.items.size()) item.params = parameters.items[i];
    if (auto cached = cache_->Get(item.hash)) {
      item.cached_status = cached->status;
      batch->items.push_back(std::move(item));
      continue;
    }
    bool joined = false;
    item.op = NewOperationLocked(request, request_id, owner, &joined);
    created.push_back(item.op);
    if (joined) {
      ++joins;
    } else {
      // Later items of the same hash join it (inflight_ is rolled back if queueing fails).
      started.push_back(item.op->computation());
      started_bytes.push_back(predicted[i] > 0 ? predicted[i] : PredictedResultBytes(*request));
      new_bytes += started_bytes.back();
      inflight_[item.hash] = item.op->computation();
    }
    batch->items.push_back(std::move(item));
  }
  std::vector<std::string> ids;
  for (const auto& c : started) ids.push_back(c->id());
  ResultRoom no_room;
  const bool room_for_results = ids.empty() || RoomForResultsLocked(new_bytes, &no_room);
  std::vector<std::shared_ptr<Operation>> journaled;
  bool stored = !cache_->CannotStore() || ids.empty();
  for (std::size_t i = 0; stored && room_for_results && i < created.size(); ++i) {
    stored = JournalAcceptedLocked(*created[i]);
    if (stored) journaled.push_back(created[i]);
  }
  if (!room_for_results || !stored || (!ids.empty() && !queue_->TryPush(ids))) {
    JournalForgetLocked(journaled);
    ForgetLocked(created);
    for (const auto& c : started) {
      auto it = inflight_.find(c->result_hash());
      if (it != inflight_.end() && it->second == c) inflight_.erase(it);
    }
    for (const auto& op : created) op->Cancel();  // detach the joins from the computations in flight
    if (!room_for_results) {
      *refused = SubmitOutcome::Kind::kResultsUnfetched;
      if (room != nullptr) *room = no_room;
    } else if (!stored) {
      *refused = SubmitOutcome::Kind::kStoreUnavailable;
    } else {
      *refused = draining_ ? SubmitOutcome::Kind::kDraining : SubmitOutcome::Kind::kQueueFull;
    }
    return nullptr;
  }
  for (std::size_t i = 0; i < started.size(); ++i) {
    computations_[started[i]->id()] = started[i];
    ReserveLocked(*started[i], started_bytes[i]);
  }
  for (std::size_t i = 0; i < joins; ++i) metrics_->CountSingleFlightJoin();
  batch->sequence = ++sequence_;
  batches_[batch->id] = batch;
  options_.logger->info(nlohmann::json{{"event", "batch_created"}, {"batch", batch->id},
                                       {"items", requests.size()}, {"new_operations", ids.size()},
                                       {"request_id", request_id}}
                            .dump());
  return batch;
}

std::shared_ptr<Operation> AnalysisService::GetOperation(const std::string& id) {
  if (auto op = store_->Get(id)) return op;
  return clustered() ? LoadClusterOperation(id) : nullptr;
}

std::vector<std::shared_ptr<Operation>> AnalysisService::ListOperations(std::uint64_t after, std::size_t limit) {
  if (!clustered()) return store_->List(after, limit);
  std::vector<std::shared_ptr<Operation>> out;
  for (const std::string& id : options_.cluster->ListOperationIds(after, limit)) {
    if (auto op = GetOperation(id)) out.push_back(std::move(op));  // an expired one is skipped
  }
  return out;
}

std::shared_ptr<Batch> AnalysisService::GetBatch(const std::string& id) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = batches_.find(id);
    if (it != batches_.end()) return it->second;
  }
  return clustered() ? LoadClusterBatch(id) : nullptr;
}

std::shared_ptr<const CachedResult> AnalysisService::ReadResult(const std::string& hash) const {
  return cache_->Read(hash);
}

api::AnalysisIntermediates AnalysisService::ReadIntermediates(const std::string& hash, api::IntermediateSlot slot) const {
  return cache_->ReadIntermediates(hash, slot);
}

Operation::CancelOutcome AnalysisService::CancelOperation(Operation& op, const std::string& request_id) {
  if (op.computation()->mirror()) return CancelInCluster(op, request_id);
  Operation::CancelOutcome out = op.Cancel();
  if (out.cancelled) {
    JournalChanged(op);
    if (out.computation_stopped && op.computation()->Snapshot().done()) JournalChanged(*op.computation());
    options_.logger->info(nlohmann::json{{"event", "operation_cancelled"}, {"operation", op.id()},
                                         {"computation", op.computation()->id()},
                                         {"computation_stopped", out.computation_stopped},
                                         {"request_id", request_id}}
                              .dump());
  }
  return out;
}

std::size_t AnalysisService::CancelBatch(const Batch& batch, const std::string& request_id) {
  std::size_t n = 0;
  for (const BatchItem& item : batch.items) {
    if (item.op && CancelOperation(*item.op, request_id).cancelled) ++n;
  }
  options_.logger->info(nlohmann::json{{"event", "batch_cancelled"}, {"batch", batch.id}, {"operations_cancelled", n},
                                       {"request_id", request_id}}
                            .dump());
  return n;
}

bool AnalysisService::Ready() const {
  if (clustered()) return !draining_ && options_.cluster->Healthy();
  return !draining_ && queue_->Size() < queue_->Capacity() && !cache_->CannotStore();
}

std::size_t AnalysisService::QueueDepth() const {
  if (!clustered()) return queue_->Size();
  try {
    return options_.cluster->QueueLength();
  } catch (const store::RedisError&) {
    return 0;
  }
}

void AnalysisService::BeginDrain() {
  if (!draining_.exchange(true)) {
    options_.logger->info(nlohmann::json{{"event", "draining"}}.dump());
  }
}

void AnalysisService::Shutdown(Clock::duration grace) {
  std::call_once(shutdown_once_, [&] {
    BeginDrain();
    const Clock::time_point until = Clock::now() + grace;
    // Until no computation is unfinished: computations_ holds every queued or running one
    // until its worker's Finished() (the queue's size and the busy count are not enough: a
    // job popped but not yet marked busy is in neither).
    auto unfinished_left = [&] {
      std::lock_guard<std::mutex> lock(mu_);
      return !computations_.empty();
    };
    while (Clock::now() < until && unfinished_left()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    queue_->Close();
    std::vector<std::shared_ptr<Computation>> unfinished;
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (const auto& [id, c] : computations_) unfinished.push_back(c);
    }
    std::size_t cancelled = 0;
    for (const auto& c : unfinished) {
      // Queued or running: every operation on it ends with the shutdown problem (503).
      c->RequestCancel(Computation::CancelReason::kShutdown);
      c->Fail({OperationError::Reason::kShutdown, 0.0, {}});
      ++cancelled;
    }
    workers_stopping_ = true;
    for (auto& t : workers_) t.join();
    if (clustered()) options_.cluster->Close();  // the subscriber, which calls into this service
    {
      std::lock_guard<std::mutex> lock(stop_mu_);
      stopping_ = true;
    }
    stop_cv_.notify_all();
    watchdog_.join();
    if (lease_keeper_.joinable()) lease_keeper_.join();
    options_.logger->info(nlohmann::json{{"event", "workers_stopped"}, {"cancelled_operations", cancelled}}.dump());
  });
}

void AnalysisService::WorkerLoop() {
  while (auto id = queue_->Pop()) {
    std::shared_ptr<Computation> op;
    {
      std::lock_guard<std::mutex> lock(mu_);
      auto it = computations_.find(*id);
      if (it != computations_.end()) op = it->second;
    }
    if (!op) continue;
    if (draining_ && op->cancel_token().IsCancelled()) {
      Finished(op);
      continue;
    }
    RunOne(op);
    Finished(op);
  }
}

void AnalysisService::Finished(const std::shared_ptr<Computation>& op) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = inflight_.find(op->result_hash());
  if (it != inflight_.end() && it->second == op) inflight_.erase(it);
  running_.erase(op);
  computations_.erase(op->id());
  if (auto r = reserved_.find(op->id()); r != reserved_.end()) {
    reserved_bytes_ -= r->second;
    reserved_.erase(r);
  }
}

void AnalysisService::CacheIntermediate(const api::ResolvedAnalysis& analysis,
                                        const api::AnalysisIntermediates& intermediates) {
  // Renders the dependency's own result document from the core object (no computation):
  // the same document its own request would produce.
  api::AnalysisResult result = api::RunAnalysisWith(analysis, RunContext{}, intermediates, nullptr);
  auto cached = std::make_shared<CachedResult>();
  cached->body = api::DumpJson(result.document, -1);
  cached->status = result.status;
  cached->message = std::move(result.message);
  cached->intermediates = intermediates;
  cache_->Put(analysis.hash(), cached);
}

void AnalysisService::RunOne(const std::shared_ptr<Computation>& op) {
  const Clock::time_point start = Clock::now();
  const auto deadline = start + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(options_.deadline_s));
  if (!op->MarkRunning(deadline)) return;  // cancelled while queued
  JournalChanged(*op);
  {
    std::lock_guard<std::mutex> lock(mu_);
    running_.insert(op);
  }
  const OperationSnapshot started = op->Snapshot();
  metrics_->ObserveQueueWait(std::chrono::duration<double>(started.start_time - started.create_time).count());
  busy_.fetch_add(1);
  spdlog::logger& log = *options_.logger;
  log.info(nlohmann::json{{"event", "operation_started"}, {"operation", op->id()}, {"kind", op->kind()},
                          {"request_id", op->request_id()}}
               .dump());
  RunContext run;
  run.cancel = &op->cancel_token();
  // With the distributed store a progress step is also published to the other processes,
  // at most every 200 ms (each is a Redis round trip; the running state and the end are
  // always published). Steady-clock ticks of the last publication; any thread may report.
  std::atomic<std::int64_t> last_published_ticks{0};
  run.on_progress = [this, &op, &last_published_ticks](double f) {
    if (!clustered()) return op->SetProgress(f);
    const std::uint64_t seen = op->Snapshot().version;
    op->SetProgress(f);
    if (op->Snapshot().version == seen) return;
    const std::int64_t now = Clock::now().time_since_epoch().count();
    std::int64_t last = last_published_ticks.load();
    constexpr std::int64_t kEveryTicks = std::chrono::duration_cast<Clock::duration>(std::chrono::milliseconds(200)).count();
    if (now - last < kEveryTicks || !last_published_ticks.compare_exchange_strong(last, now)) return;
    PublishClusterState(*op);
  };
  run.on_diagnostic = [&log, &op](const std::string& message) {
    log.warn(nlohmann::json{{"event", "numerics_diagnostic"}, {"operation", op->id()},
                            {"request_id", op->request_id()}, {"message", message}}
                 .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  };
  std::string outcome;
  // Publication waits until the metrics are recorded, so that a client that saw the
  // operation done also sees it counted.
  std::function<void()> publish;
  try {
    // A partition depends on a dispersal result and an end-point set, a simulate with an
    // optimal strategy on a value function: take them from the cache when it has them
    // (counted as hits or misses), and cache what was computed here under their own keys.
    api::AnalysisIntermediates given, produced;
    const std::vector<api::Dependency> dependencies = api::DependenciesOf(op->analysis());
    for (const api::Dependency& d : dependencies) {
      const api::AnalysisIntermediates found = cache_->GetIntermediates(d.analysis->hash(), d.slot);
      if (!found.Has(d.slot)) continue;
      given.MergeFrom(found);
      log.info(nlohmann::json{{"event", "dependency_reused"}, {"operation", op->id()},
                              {"slot", api::IntermediateSlotToString(d.slot)}, {"result_hash", d.analysis->hash()},
                              {"request_id", op->request_id()}}
                   .dump());
    }
    api::AnalysisResult result = analyze_with_(op->analysis(), run, given, &produced);
    if (op->cancel_token().IsCancelled() || result.status == Status::kCancelled) {
      OperationError error;
      switch (op->cancel_reason()) {
        case Computation::CancelReason::kDeadline:
          error = {OperationError::Reason::kDeadline, options_.deadline_s, {}};
          break;
        case Computation::CancelReason::kShutdown: error.reason = OperationError::Reason::kShutdown; break;
        case Computation::CancelReason::kClient:
        case Computation::CancelReason::kNone: error.reason = OperationError::Reason::kCancelledByClient; break;
      }
      outcome = error.reason == OperationError::Reason::kDeadline ? "deadline" : "cancelled";
      publish = [op, error] { op->Fail(error); };
    } else if (result.over_budget) {
      // The runtime guard ended it: the document is incomplete, nothing is kept.
      publish = [op, over = *result.over_budget] { op->Fail({OperationError::Reason::kOverBudget, 0.0, {}, over}); };
      outcome = "over_budget";
    } else if (std::string body = api::DumpJson(result.document, -1);
               static_cast<double>(body.size()) > options_.budget.max_output_bytes) {
      // A document over the output budget is not kept (the cache, the operation).
      api::OverBudget over;
      over.resource = api::Resource::kOutput;
      over.figure = static_cast<double>(body.size());
      over.budget = options_.budget.max_output_bytes;
      over.measured = true;
      over.basis = "the rendered result document";
      publish = [op, over] { op->Fail({OperationError::Reason::kOverBudget, 0.0, {}, over}); };
      outcome = "over_budget";
    } else {
      auto cached = std::make_shared<CachedResult>();
      cached->body = std::move(body);
      cached->status = result.status;
      cached->message = std::move(result.message);
      if (dependencies.empty()) cached->intermediates = produced;  // its own (endpoints, dispersal, capture_region)
      // Held for its first reader until the operation's time to live ends (result_cache.h).
      cache_->PutHeld(op->result_hash(), cached,
                      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                         std::chrono::duration<double>(options_.operation_ttl_s)));
      if (!cache_->Peek(op->result_hash())) {
        log.warn(nlohmann::json{{"event", "result_not_cached"}, {"operation", op->id()}, {"bytes", cached->Bytes()},
                                {"request_id", op->request_id()}}
                     .dump());
      }
      for (const api::Dependency& d : dependencies) {
        if (given.Has(d.slot) || !produced.Has(d.slot)) continue;
        CacheIntermediate(*d.analysis, produced.Pick(d.slot));
      }
      publish = [op, status = cached->status] { op->Succeed(status); };
      outcome = cached->status == Status::kOk ? "ok" : "not_ok";
    }
  } catch (const std::exception& e) {
    log.error(nlohmann::json{{"event", "operation_internal_error"}, {"operation", op->id()},
                             {"request_id", op->request_id()}, {"what", e.what()}}
                  .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    publish = [op] { op->Fail({OperationError::Reason::kInternal, 0.0, op->request_id()}); };
    outcome = "internal_error";
  } catch (...) {
    log.error(nlohmann::json{{"event", "operation_internal_error"}, {"operation", op->id()}}.dump());
    publish = [op] { op->Fail({OperationError::Reason::kInternal, 0.0, {}}); };
    outcome = "internal_error";
  }
  const double seconds = Seconds(Clock::now() - start);
  metrics_->ObserveOperation(op->kind(), outcome, seconds);
  log.info(nlohmann::json{{"event", "operation_finished"}, {"operation", op->id()}, {"outcome", outcome},
                          {"seconds", seconds}, {"request_id", op->request_id()}}
               .dump());
  if (publish) publish();
  // A computation the shutdown stopped stays queued/running in the store: it runs again
  // after the restart.
  const OperationSnapshot end = op->Snapshot();
  if (!(end.error && end.error->reason == OperationError::Reason::kShutdown)) JournalChanged(*op);
  // Last: whoever sees this worker idle also sees its outcome counted and published.
  busy_.fetch_sub(1);
}

void AnalysisService::WatchdogLoop() {
  Clock::time_point next_expiry = Clock::now();
  const auto ttl = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.operation_ttl_s));
  std::unique_lock<std::mutex> lock(stop_mu_);
  while (!stopping_) {
    stop_cv_.wait_for(lock, std::chrono::milliseconds(10));
    if (stopping_) break;
    std::vector<std::shared_ptr<Computation>> running;
    {
      std::lock_guard<std::mutex> l(mu_);
      running.assign(running_.begin(), running_.end());
    }
    const Clock::time_point now = Clock::now();
    for (const auto& op : running) {
      const auto d = op->deadline();
      if (d && now >= *d && !op->cancel_token().IsCancelled()) {
        op->RequestCancel(Computation::CancelReason::kDeadline);
      }
    }
    if (now >= next_expiry) {
      // The TTL sweep (operations in memory and in the store, batches, mirrors) once a
      // second: a done operation outlives its TTL by at most 1 s, and the store sees one
      // DELETE a second, not five.
      next_expiry = now + std::chrono::seconds(1);
      const std::size_t n = store_->Expire(ttl);
      if (options_.journal != nullptr) {
        try {
          options_.journal->ExpireDoneBefore(WallClock::now() - std::chrono::duration_cast<WallClock::duration>(ttl));
        } catch (const store::StoreError& e) {
          options_.logger->error(nlohmann::json{{"event", "store_write_failed"}, {"error", e.what()}}.dump());
        }
      }
      std::lock_guard<std::mutex> l(mu_);
      for (auto it = mirrors_.begin(); it != mirrors_.end();) {
        it = it->second.expired() ? mirrors_.erase(it) : std::next(it);
      }
      for (auto it = batches_.begin(); it != batches_.end();) {
        bool all_done = true;
        for (const auto& item : it->second->items) {
          if (item.op && !item.op->done_at()) all_done = false;
        }
        const auto age = WallClock::now() - it->second->create_time;
        if (all_done && age >= ttl) {
          it = batches_.erase(it);
        } else {
          ++it;
        }
      }
      if (n > 0) metrics_->CountExpiredOperations(n);
    }
  }
}

void RegisterServiceMetrics(Metrics* metrics, const AnalysisService& service) {
  const AnalysisService* svc = &service;
  metrics->AddGauge("pkbarrier_queue_depth", "Operations waiting in the queue.",
                    [svc] { return static_cast<double>(svc->QueueDepth()); });
  metrics->AddGauge("pkbarrier_busy_workers", "Workers running an operation.",
                    [svc] { return static_cast<double>(svc->BusyWorkers()); });
  metrics->AddCounter("pkbarrier_cache_hits_total", "Result cache hits since start (a partition's dependencies included).",
                      [svc] { return static_cast<double>(svc->cache().Hits()); });
  metrics->AddCounter("pkbarrier_cache_misses_total", "Result cache misses since start (a partition's dependencies included).",
                      [svc] { return static_cast<double>(svc->cache().Misses()); });
  metrics->AddGauge("pkbarrier_cache_bytes", "Bytes held by the result cache (documents and core objects).",
                    [svc] { return static_cast<double>(svc->cache().Bytes()); });
  metrics->AddCounter("pkbarrier_jobs_finished_total",
                      "Distributed store: jobs whose end this process's workers recorded.",
                      [svc] { return static_cast<double>(svc->JobsFinished()); });
  metrics->AddCounter("pkbarrier_jobs_finished_twice_total",
                      "Distributed store: jobs this process ran to their end after another worker had recorded "
                      "theirs (a job run to completion twice).",
                      [svc] { return static_cast<double>(svc->JobsFinishedTwice()); });
  metrics->AddCounter("pkbarrier_jobs_reclaimed_total",
                      "Distributed store: jobs this process took over from a worker whose lease ran out.",
                      [svc] { return static_cast<double>(svc->JobsReclaimed()); });
  metrics->AddGauge("pkbarrier_cache_held_bytes",
                    "Bytes of finished results held in the cache for their first reader (not yet fetched).",
                    [svc] { return static_cast<double>(svc->cache().HeldBytes()); });
}

}  // namespace pkbarrier::server
