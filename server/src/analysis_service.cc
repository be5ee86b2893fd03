#include "analysis_service.h"

#include <random>

#include "pkbarrier/api/analysis.h"
#include "pkbarrier/api/json_output.h"
#include "pkbarrier/api/problem.h"
#include "pkbarrier/api/version.h"

namespace pkbarrier::server {
namespace {

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

std::string RandomId() {
  thread_local std::mt19937_64 rng{std::random_device{}() ^
                                   static_cast<std::uint64_t>(Clock::now().time_since_epoch().count())};
  static constexpr char kHex[] = "0123456789abcdef";
  std::uint64_t v = rng();
  std::string id(16, '0');
  for (int i = 0; i < 16; ++i) id[static_cast<std::size_t>(i)] = kHex[(v >> (4 * i)) & 0xf];
  return id;
}

AnalysisService::AnalysisService(ServiceOptions options, Metrics* metrics, std::unique_ptr<JobQueue> queue,
                                 std::unique_ptr<OperationStore> store, std::unique_ptr<ResultCache> cache)
    : options_(std::move(options)),
      metrics_(metrics),
      queue_(std::move(queue)),
      store_(std::move(store)),
      cache_(std::move(cache)) {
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
  for (int i = 0; i < std::max(1, options_.workers); ++i) workers_.emplace_back([this] { WorkerLoop(); });
  watchdog_ = std::thread([this] { WatchdogLoop(); });
}

AnalysisService::~AnalysisService() { Shutdown(Clock::duration::zero()); }

std::shared_ptr<Operation> AnalysisService::NewOperationLocked(const Analysis& analysis,
                                                               const std::string& request_id) {
  return std::make_shared<Operation>(RandomId(), ++sequence_, analysis, request_id);
}

SubmitOutcome AnalysisService::Submit(const Analysis& analysis, const std::string& request_id) {
  SubmitOutcome out;
  out.hash = analysis->hash();
  if (draining_) {
    out.kind = SubmitOutcome::Kind::kDraining;
    return out;
  }
  if ((out.cached = cache_->Get(out.hash))) {
    out.kind = SubmitOutcome::Kind::kCached;
    return out;
  }
  std::lock_guard<std::mutex> lock(mu_);
  auto it = inflight_.find(out.hash);
  if (it != inflight_.end()) {
    out.kind = SubmitOutcome::Kind::kJoined;
    out.op = it->second;
    metrics_->CountSingleFlightJoin();
    return out;
  }
  auto op = NewOperationLocked(analysis, request_id);
  store_->Put(op);
  inflight_[out.hash] = op;
  if (!queue_->TryPush({op->id()})) {
    store_->Erase(op->id());
    inflight_.erase(out.hash);
    out.kind = draining_ ? SubmitOutcome::Kind::kDraining : SubmitOutcome::Kind::kQueueFull;
    return out;
  }
  out.kind = SubmitOutcome::Kind::kQueued;
  out.op = op;
  options_.logger->info(nlohmann::json{{"event", "operation_queued"}, {"operation", op->id()},
                                       {"kind", op->kind()}, {"result_hash", out.hash}, {"request_id", request_id}}
                            .dump());
  return out;
}

std::shared_ptr<Batch> AnalysisService::SubmitBatch(const std::vector<Analysis>& requests,
                                                    const std::string& request_id, SubmitOutcome::Kind* refused) {
  if (draining_) {
    *refused = SubmitOutcome::Kind::kDraining;
    return nullptr;
  }
  auto batch = std::make_shared<Batch>();
  batch->id = RandomId();
  batch->create_time = WallClock::now();
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::shared_ptr<Operation>> created;
  std::unordered_map<std::string, std::shared_ptr<Operation>> local;  // duplicates inside the batch
  for (std::size_t i = 0; i < requests.size(); ++i) {
    BatchItem item;
    item.hash = requests[i]->hash();
    if ((item.cached = cache_->Get(item.hash))) {
      batch->items.push_back(item);
      continue;
    }
    auto it = inflight_.find(item.hash);
    auto jt = local.find(item.hash);
    if (it != inflight_.end()) {
      item.op = it->second;
    } else if (jt != local.end()) {
      item.op = jt->second;
    } else {
      item.op = NewOperationLocked(requests[i], request_id);
      local[item.hash] = item.op;
      created.push_back(item.op);
    }
    batch->items.push_back(item);
  }
  std::vector<std::string> ids;
  for (const auto& op : created) {
    store_->Put(op);
    inflight_[op->result_hash()] = op;
    ids.push_back(op->id());
  }
  if (!ids.empty() && !queue_->TryPush(ids)) {
    for (const auto& op : created) {
      store_->Erase(op->id());
      inflight_.erase(op->result_hash());
    }
    *refused = draining_ ? SubmitOutcome::Kind::kDraining : SubmitOutcome::Kind::kQueueFull;
    return nullptr;
  }
  batch->sequence = ++sequence_;
  batches_[batch->id] = batch;
  options_.logger->info(nlohmann::json{{"event", "batch_created"}, {"batch", batch->id},
                                       {"items", requests.size()}, {"new_operations", ids.size()},
                                       {"request_id", request_id}}
                            .dump());
  return batch;
}

std::shared_ptr<Operation> AnalysisService::GetOperation(const std::string& id) const { return store_->Get(id); }

std::vector<std::shared_ptr<Operation>> AnalysisService::ListOperations(std::uint64_t after, std::size_t limit) const {
  return store_->List(after, limit);
}

std::shared_ptr<Batch> AnalysisService::GetBatch(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = batches_.find(id);
  return it == batches_.end() ? nullptr : it->second;
}

std::shared_ptr<const CachedResult> AnalysisService::PeekResult(const std::string& hash) const {
  return cache_->Peek(hash);
}

bool AnalysisService::Ready() const { return !draining_ && queue_->Size() < queue_->Capacity(); }

void AnalysisService::BeginDrain() {
  if (!draining_.exchange(true)) {
    options_.logger->info(nlohmann::json{{"event", "draining"}}.dump());
  }
}

void AnalysisService::Shutdown(Clock::duration grace) {
  std::call_once(shutdown_once_, [&] {
    BeginDrain();
    const Clock::time_point until = Clock::now() + grace;
    while (Clock::now() < until && (queue_->Size() > 0 || busy_.load() > 0)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    queue_->Close();
    std::size_t cancelled = 0;
    for (const auto& op : store_->Active()) {
      op->RequestCancel(Operation::CancelReason::kShutdown);
      op->Fail({OperationError::Reason::kShutdown, 0.0, {}});
      ++cancelled;
    }
    for (auto& t : workers_) t.join();
    {
      std::lock_guard<std::mutex> lock(stop_mu_);
      stopping_ = true;
    }
    stop_cv_.notify_all();
    watchdog_.join();
    options_.logger->info(nlohmann::json{{"event", "workers_stopped"}, {"cancelled_operations", cancelled}}.dump());
  });
}

void AnalysisService::WorkerLoop() {
  while (auto id = queue_->Pop()) {
    std::shared_ptr<Operation> op = store_->Get(*id);
    if (!op) continue;
    if (draining_ && op->cancel_token().IsCancelled()) {
      Finished(op);
      continue;
    }
    RunOne(op);
    Finished(op);
  }
}

void AnalysisService::Finished(const std::shared_ptr<Operation>& op) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = inflight_.find(op->result_hash());
  if (it != inflight_.end() && it->second == op) inflight_.erase(it);
  running_.erase(op);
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

void AnalysisService::RunOne(const std::shared_ptr<Operation>& op) {
  const Clock::time_point start = Clock::now();
  const auto deadline = start + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(options_.deadline_s));
  if (!op->MarkRunning(deadline)) return;  // cancelled while queued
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
  run.on_progress = [&op](double f) { op->SetProgress(f); };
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
      if (auto c = cache_->Get(d.analysis->hash())) given.MergeFrom(c->intermediates.Pick(d.slot));
    }
    api::AnalysisResult result = analyze_with_(op->analysis(), run, given, &produced);
    if (op->cancel_token().IsCancelled() || result.status == Status::kCancelled) {
      OperationError error;
      switch (op->cancel_reason()) {
        case Operation::CancelReason::kDeadline:
          error = {OperationError::Reason::kDeadline, options_.deadline_s, {}};
          break;
        case Operation::CancelReason::kShutdown: error.reason = OperationError::Reason::kShutdown; break;
        case Operation::CancelReason::kClient:
        case Operation::CancelReason::kNone: error.reason = OperationError::Reason::kCancelledByClient; break;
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
      cache_->Put(op->result_hash(), cached);
      for (const api::Dependency& d : dependencies) {
        if (given.Has(d.slot) || !produced.Has(d.slot)) continue;
        CacheIntermediate(*d.analysis, produced.Pick(d.slot));
      }
      publish = [op, cached] { op->Succeed(cached); };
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
  busy_.fetch_sub(1);
  const double seconds = Seconds(Clock::now() - start);
  metrics_->ObserveOperation(op->kind(), outcome, seconds);
  log.info(nlohmann::json{{"event", "operation_finished"}, {"operation", op->id()}, {"outcome", outcome},
                          {"seconds", seconds}, {"request_id", op->request_id()}}
               .dump());
  if (publish) publish();
}

void AnalysisService::WatchdogLoop() {
  Clock::time_point next_expiry = Clock::now();
  const auto ttl = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.operation_ttl_s));
  std::unique_lock<std::mutex> lock(stop_mu_);
  while (!stopping_) {
    stop_cv_.wait_for(lock, std::chrono::milliseconds(10));
    if (stopping_) break;
    std::vector<std::shared_ptr<Operation>> running;
    {
      std::lock_guard<std::mutex> l(mu_);
      running.assign(running_.begin(), running_.end());
    }
    const Clock::time_point now = Clock::now();
    for (const auto& op : running) {
      const auto d = op->deadline();
      if (d && now >= *d && !op->cancel_token().IsCancelled()) {
        op->RequestCancel(Operation::CancelReason::kDeadline);
      }
    }
    if (now >= next_expiry) {
      next_expiry = now + std::chrono::milliseconds(200);
      const std::size_t n = store_->Expire(ttl);
      std::lock_guard<std::mutex> l(mu_);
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
}

}  // namespace pkbarrier::server
