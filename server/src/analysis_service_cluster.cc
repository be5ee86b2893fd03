// AnalysisService with the distributed store (`--store redis://…`, issue 13): the member
// functions that place operations in Redis, follow the ones other processes run (mirrors)
// and run jobs from the Redis stream. analysis_service.h says when each is called;
// store/redis_cluster.h says what is stored where.
#include <unistd.h>

#include <chrono>
#include <thread>

#include <nlohmann/json.hpp>

#include "analysis_service.h"
#include "pkbarrier/api/validation.h"
#include "store/cluster_result_cache.h"

namespace pkbarrier::server {
namespace {

using nlohmann::json;
using store::RedisCluster;
using store::RedisError;

std::string ErrorText(const std::exception& e) { return e.what(); }

}  // namespace

std::shared_ptr<Computation> AnalysisService::MirrorLocked(const std::string& id, const Analysis& analysis,
                                                           const std::string& state, std::uint64_t rev) {
  if (auto it = mirrors_.find(id); it != mirrors_.end()) {
    if (auto live = it->second.lock()) {
      live->ApplyRemote(rev, store::OperationSnapshotFromJson(state));
      return live;
    }
  }
  auto mirror = Computation::Mirror(id, analysis, "", store::OperationSnapshotFromJson(state), rev);
  mirrors_[id] = mirror;
  return mirror;
}

std::shared_ptr<Operation> AnalysisService::PlaceInCluster(const Analysis& analysis, const std::string& request_id,
                                                           const std::string& owner, bool* joined) {
  RedisCluster& cluster = *options_.cluster;
  RedisCluster::NewOperation n;
  n.op_id = NewResourceId();
  n.computation_id = n.op_id;
  n.result_hash = analysis->hash();
  n.request_json = analysis->canonical().dump();
  n.request_id = request_id;
  n.owner = owner;
  n.sequence = cluster.NextSequence();
  const WallClock::time_point now = WallClock::now();
  n.create_ms = store::ToEpochMs(now);
  OperationSnapshot queued;
  queued.create_time = now;
  n.queued_state = store::OperationSnapshotToJson(queued);
  const RedisCluster::Placed placed = cluster.PlaceOperation(n);
  if (placed.queue_full) return nullptr;
  *joined = placed.joined;
  std::shared_ptr<Operation> op;
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto computation = MirrorLocked(placed.computation_id, analysis, placed.state, placed.rev);
    op = std::make_shared<Operation>(n.op_id, n.sequence, computation, request_id, now, owner);
    store_->Put(op);
  }
  // An event published between the placement and the mirror's registration was not seen:
  // read the state once more (ApplyRemote ignores what is not newer).
  RefreshMirror(*op->computation());
  return op;
}

void AnalysisService::RefreshMirror(Computation& mirror) {
  if (auto c = options_.cluster->LoadComputation(mirror.id())) {
    mirror.ApplyRemote(c->rev, store::OperationSnapshotFromJson(c->state));
  }
}

void AnalysisService::RefreshOwnEnd(Operation& op) {
  if (auto stored = options_.cluster->LoadOperation(op.id()); stored && stored->own_end) {
    op.ApplyOwnEnd(store::OperationSnapshotFromJson(*stored->own_end));
  }
}

SubmitOutcome AnalysisService::SubmitToCluster(const Analysis& analysis, const std::string& request_id,
                                               const std::string& owner) {
  SubmitOutcome out;
  out.hash = analysis->hash();
  if ((out.cached = cache_->Get(out.hash))) {
    out.kind = SubmitOutcome::Kind::kCached;
    return out;
  }
  try {
    bool joined = false;
    out.op = PlaceInCluster(analysis, request_id, owner, &joined);
    if (!out.op) {
      out.kind = SubmitOutcome::Kind::kQueueFull;
      return out;
    }
    out.kind = joined ? SubmitOutcome::Kind::kJoined : SubmitOutcome::Kind::kQueued;
    if (joined) metrics_->CountSingleFlightJoin();
    options_.logger->info(json{{"event", joined ? "operation_joined" : "operation_queued"},
                               {"operation", out.op->id()},
                               {"computation", out.op->computation()->id()},
                               {"kind", out.op->kind()},
                               {"result_hash", out.hash},
                               {"request_id", request_id}}
                              .dump());
  } catch (const RedisError& e) {
    options_.logger->error(json{{"event", "store_write_failed"}, {"store", "redis"}, {"error", ErrorText(e)}}.dump());
    out.op = nullptr;
    out.kind = SubmitOutcome::Kind::kStoreUnavailable;
  }
  return out;
}

std::shared_ptr<Batch> AnalysisService::SubmitBatchToCluster(const std::vector<Analysis>& requests,
                                                             const std::string& request_id,
                                                             SubmitOutcome::Kind* refused, const std::string& owner,
                                                             const api::BatchParameters& parameters) {
  auto batch = std::make_shared<Batch>();
  batch->id = NewResourceId();
  batch->owner = owner;
  batch->create_time = WallClock::now();
  batch->sweep_pointers = parameters.pointers;
  std::vector<std::shared_ptr<Operation>> created;
  bool accepted = false;
  try {
    std::set<std::string> uncached;
    for (const Analysis& r : requests) {
      if (!cache_->Peek(r->hash())) uncached.insert(r->hash());
    }
    if (!options_.cluster->QueueHasRoomFor(uncached.size())) {
      *refused = SubmitOutcome::Kind::kQueueFull;
      return nullptr;
    }
    bool queue_filled = false;
    for (std::size_t i = 0; i < requests.size(); ++i) {
      const Analysis& request = requests[i];
      BatchItem item;
      item.hash = request->hash();
      if (i < parameters.items.size()) item.params = parameters.items[i];
      if (auto cached = cache_->Get(item.hash)) {
        item.cached_status = cached->status;
      } else {
        bool joined = false;
        item.op = PlaceInCluster(request, request_id, owner, &joined);
        if (!item.op) {  // the queue filled meanwhile: undone below
          queue_filled = true;
          break;
        }
        created.push_back(item.op);
        if (joined) metrics_->CountSingleFlightJoin();
      }
      batch->items.push_back(std::move(item));
    }
    if (queue_filled) {
      *refused = SubmitOutcome::Kind::kQueueFull;
    } else {
      batch->sequence = options_.cluster->NextSequence();
      json items = json::array();
      for (const BatchItem& item : batch->items) {
        json j = {{"hash", item.hash}};
        if (item.cached_status) j["cached_status"] = StatusToString(*item.cached_status);
        if (item.op) j["op"] = item.op->id();
        if (!item.params.empty()) j["params"] = item.params;
        items.push_back(std::move(j));
      }
      options_.cluster->PutBatch(batch->id, json{{"id", batch->id},
                                                 {"owner", owner},
                                                 {"sequence", batch->sequence},
                                                 {"create_ms", store::ToEpochMs(batch->create_time)},
                                                 {"sweep_pointers", batch->sweep_pointers},
                                                 {"items", items}}
                                                .dump());
      accepted = true;
    }
  } catch (const RedisError& e) {
    options_.logger->error(json{{"event", "store_write_failed"}, {"store", "redis"}, {"error", ErrorText(e)}}.dump());
    *refused = SubmitOutcome::Kind::kStoreUnavailable;
  }
  if (!accepted) {  // refused: the operations placed so far are cancelled
    for (const auto& op : created) {
      try {
        CancelInCluster(*op, request_id);
      } catch (const RedisError&) {  // it runs; nothing refers to it (at-least-once, harmless)
      }
    }
    return nullptr;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    batches_[batch->id] = batch;
  }
  options_.logger->info(json{{"event", "batch_created"}, {"batch", batch->id}, {"items", requests.size()},
                             {"new_operations", created.size()}, {"request_id", request_id}}
                            .dump());
  return batch;
}

std::shared_ptr<Operation> AnalysisService::LoadClusterOperation(const std::string& id) {
  RedisCluster& cluster = *options_.cluster;
  const auto stored = cluster.LoadOperation(id);
  if (!stored) return nullptr;
  const auto computation = cluster.LoadComputation(stored->computation_id);
  if (!computation) return nullptr;  // expired meanwhile
  auto analysis = api::ValidateAnalysisRequest(json::parse(computation->request_json, nullptr, false));
  if (!analysis) return nullptr;  // written by a build with other rules: not this one's to serve
  std::shared_ptr<Operation> op;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (auto local = store_->Get(id)) return local;
    auto mirror = MirrorLocked(stored->computation_id, analysis.value(), computation->state, computation->rev);
    op = std::make_shared<Operation>(id, stored->sequence, mirror, stored->request_id, store::FromEpochMs(stored->create_ms),
                                     stored->owner);
    if (stored->own_end) op->ApplyOwnEnd(store::OperationSnapshotFromJson(*stored->own_end));
    store_->Put(op);
  }
  // What was published between the reads above and the registration was not seen: read
  // the computation and this operation's own end once more (both only move forward).
  RefreshMirror(*op->computation());
  RefreshOwnEnd(*op);
  return op;
}

std::shared_ptr<Batch> AnalysisService::LoadClusterBatch(const std::string& id) {
  const auto text = options_.cluster->LoadBatch(id);
  if (!text) return nullptr;
  const json j = json::parse(*text, nullptr, false);
  if (!j.is_object() || !j.contains("items") || !j["items"].is_array()) return nullptr;
  auto batch = std::make_shared<Batch>();
  batch->id = id;
  batch->owner = j.value("owner", "");
  batch->sequence = j.value("sequence", std::uint64_t{0});
  batch->create_time = store::FromEpochMs(j.value("create_ms", std::int64_t{0}));
  if (j.contains("sweep_pointers") && j["sweep_pointers"].is_array()) {
    for (const json& p : j["sweep_pointers"]) {
      if (p.is_string()) batch->sweep_pointers.push_back(p.get<std::string>());
    }
  }
  for (const json& item : j["items"]) {
    BatchItem b;
    b.hash = item.value("hash", "");
    if (item.contains("params") && item["params"].is_object()) b.params = item["params"];
    if (item.contains("cached_status")) {
      Status status = Status::kOk;
      if (StringToStatus(item.value("cached_status", ""), &status)) b.cached_status = status;
    }
    if (item.contains("op")) {
      b.op = GetOperation(item.value("op", ""));
      if (!b.op) return nullptr;  // an operation of it expired: so did the batch
    }
    batch->items.push_back(std::move(b));
  }
  std::lock_guard<std::mutex> lock(mu_);
  batches_[id] = batch;
  return batch;
}

Operation::CancelOutcome AnalysisService::CancelInCluster(Operation& op, const std::string& request_id) {
  Operation::CancelOutcome out;
  out.snapshot = op.Snapshot();
  if (out.snapshot.done()) return out;
  const OperationSnapshot end = EndedByClient(out.snapshot);
  OperationSnapshot queued_cancelled = end;
  queued_cancelled.error = OperationError{OperationError::Reason::kCancelledBeforeStart, 0.0, {}};
  const RedisCluster::Cancelled c =
      options_.cluster->CancelOperation(op.id(), op.computation()->id(), store::OperationSnapshotToJson(end),
                                        store::OperationSnapshotToJson(queued_cancelled));
  if (!c.cancelled) {
    // Done already, perhaps by another node: show what Redis has before answering 409.
    RefreshMirror(*op.computation());
    RefreshOwnEnd(op);
    out.snapshot = op.Snapshot();
    return out;
  }
  op.ApplyOwnEnd(end);
  out.cancelled = true;
  out.computation_stopped = c.computation_stopped;
  out.snapshot = op.Snapshot();
  options_.logger->info(json{{"event", "operation_cancelled"}, {"operation", op.id()},
                             {"computation", op.computation()->id()},
                             {"computation_stopped", c.computation_stopped}, {"request_id", request_id}}
                            .dump());
  return out;
}

void AnalysisService::StartClusterEvents() {
  RedisCluster::Listener listener;
  listener.computation = [this](const std::string& id, std::uint64_t rev, const std::string& state) {
    std::shared_ptr<Computation> mirror;
    {
      std::lock_guard<std::mutex> lock(mu_);
      auto it = mirrors_.find(id);
      if (it != mirrors_.end()) mirror = it->second.lock();
    }
    if (mirror) mirror->ApplyRemote(rev, store::OperationSnapshotFromJson(state));
  };
  listener.operation_ended = [this](const std::string& id, const std::string& own_end) {
    if (auto op = store_->Get(id)) op->ApplyOwnEnd(store::OperationSnapshotFromJson(own_end));
  };
  listener.cancel = [this](const std::string& id) {
    std::shared_ptr<Computation> running;
    {
      std::lock_guard<std::mutex> lock(mu_);
      auto it = computations_.find(id);
      if (it != computations_.end()) running = it->second;
    }
    if (running) {
      running->RequestCancel(Computation::CancelReason::kClient);
      options_.logger->info(json{{"event", "job_cancel_received"}, {"computation", id}}.dump());
    }
  };
  listener.resubscribed = [this] { ResyncMirrors(); };
  options_.cluster->Subscribe(std::move(listener));
}

void AnalysisService::ResyncMirrors() {
  std::vector<std::shared_ptr<Computation>> mirrors;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto it = mirrors_.begin(); it != mirrors_.end();) {
      if (auto m = it->second.lock()) {
        mirrors.push_back(std::move(m));
        ++it;
      } else {
        it = mirrors_.erase(it);
      }
    }
  }
  try {
    for (const auto& m : mirrors) {
      if (!m->Snapshot().done()) RefreshMirror(*m);
    }
    for (const auto& op : store_->List(0, store_->Size())) {
      if (!op->Snapshot().done()) RefreshOwnEnd(*op);
    }
  } catch (const RedisError&) {  // lost again: the next subscription resyncs
  }
}

void AnalysisService::PublishClusterState(const Computation& computation) {
  const OperationSnapshot s = computation.Snapshot();
  if (s.done()) return;  // a job's end is recorded by RunClusterJob, after its result
  const bool was_healthy = options_.cluster->Healthy();
  try {
    options_.cluster->UpdateComputation(computation.id(), store::OperationSnapshotToJson(s));
  } catch (const RedisError& e) {  // a progress step is lost; the end is retried
    if (!was_healthy) return;  // logged once per outage, not once per step
    options_.logger->warn(json{{"event", "store_write_failed"}, {"store", "redis"}, {"computation", computation.id()},
                               {"error", ErrorText(e)}}
                              .dump());
  }
}

void AnalysisService::KeepClusterLeases() {
  std::vector<std::string> entries;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (const auto& [computation, entry] : leased_entries_) entries.push_back(entry);
  }
  try {
    options_.cluster->KeepLeases(options_.consumer, entries);
  } catch (const RedisError&) {  // Redis is down: the lease cannot run out on its idle clock either
  }
}

void AnalysisService::LeaseKeeperLoop() {
  // A third of the lease, at most 1 s (also the pace of the readiness probe to Redis). Its
  // own thread: with Redis down each call waits for its timeout, which must not hold up
  // the watchdog's deadlines.
  const auto every = std::min<Clock::duration>(
      std::chrono::seconds(1),
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.lease_s / 3)));
  std::unique_lock<std::mutex> lock(stop_mu_);
  while (!stop_cv_.wait_for(lock, every, [this] { return stopping_; })) {
    lock.unlock();
    KeepClusterLeases();
    if (!options_.cluster->Healthy()) options_.cluster->Ping();  // readiness comes back without traffic
    lock.lock();
  }
}

void AnalysisService::ClusterWorkerLoop() {
  const auto lease = std::chrono::milliseconds(static_cast<long long>(options_.lease_s * 1000));
  auto backoff = std::chrono::milliseconds(100);
  while (!draining_) {
    std::optional<RedisCluster::Job> job;
    try {
      job = options_.cluster->NextJob(options_.consumer, lease, std::chrono::milliseconds(1000));
      backoff = std::chrono::milliseconds(100);
    } catch (const RedisError&) {
      std::this_thread::sleep_for(backoff);
      backoff = std::min(backoff * 2, std::chrono::milliseconds(2000));
      continue;
    }
    // Read just as the drain began: left pending, another worker takes it over.
    if (job && !draining_) RunClusterJob(*job);
  }
}

void AnalysisService::RunClusterJob(const RedisCluster::Job& job) {
  RedisCluster& cluster = *options_.cluster;
  spdlog::logger& log = *options_.logger;
  std::optional<RedisCluster::StoredComputation> stored;
  try {
    stored = cluster.LoadComputation(job.computation_id);
    if (!stored || stored->done) {  // expired, or ended (cancelled while queued)
      cluster.DropJob(job.entry_id);
      return;
    }
  } catch (const RedisError&) {
    return;  // still pending on this consumer: taken over after the lease
  }
  if (job.reclaimed) {
    ++jobs_reclaimed_;
    log.info(json{{"event", "job_reclaimed"}, {"computation", job.computation_id}, {"entry", job.entry_id},
                  {"consumer", options_.consumer}}
                 .dump());
  }
  auto analysis = api::ValidateAnalysisRequest(json::parse(stored->request_json, nullptr, false));
  std::shared_ptr<Computation> computation;  // when it runs here
  OperationSnapshot end;
  if (!analysis) {
    // Submitted by a build whose rules this one does not share: an internal error, not a run.
    end = store::OperationSnapshotFromJson(stored->state);
    end.state = OperationState::kFailed;
    end.end_time = WallClock::now();
    end.error = OperationError{OperationError::Reason::kInternal, 0.0, stored->request_id};
  } else if (stored->cancelled) {
    // Cancelled while its last worker ran it, and that worker died: end it here.
    end = EndedByClient(store::OperationSnapshotFromJson(stored->state));
  } else {
    computation = std::make_shared<Computation>(job.computation_id, analysis.value(), stored->request_id);
    computation->TryAttach();
    {
      std::lock_guard<std::mutex> lock(mu_);
      computations_[computation->id()] = computation;
      leased_entries_[computation->id()] = job.entry_id;
    }
    // A cancel published before the registration above reached no one: read it here.
    try {
      if (auto now = cluster.LoadComputation(job.computation_id); now && now->cancelled) {
        computation->RequestCancel(Computation::CancelReason::kClient);
      }
    } catch (const RedisError&) {  // the run goes on; a cancel after this is delivered
    }
    RunOne(computation);
    end = computation->Snapshot();
  }
  // The service stops: the job stays pending, and another worker takes it over.
  const bool stopped_by_shutdown = end.error && end.error->reason == OperationError::Reason::kShutdown;
  // Record the end, after the result (a reader that sees it succeeded finds the result).
  for (auto backoff = std::chrono::milliseconds(100); !stopped_by_shutdown;) {
    try {
      if (computation && end.state == OperationState::kSucceeded) {
        static_cast<store::ClusterResultCache&>(*cache_).Store(computation->result_hash());
      }
      const RedisCluster::Finish finish = cluster.FinishComputation(
          job.computation_id, store::OperationSnapshotToJson(end), options_.consumer, job.entry_id);
      const char* event = "job_already_ended";  // cancelled while queued: nothing ran to its end
      if (finish == RedisCluster::Finish::kRecorded) {
        ++jobs_finished_;
        event = "job_finished";
      } else if (finish == RedisCluster::Finish::kDuplicate) {
        ++jobs_finished_twice_;
        event = "job_finished_twice";
      }
      log.info(json{{"event", event}, {"computation", job.computation_id}, {"consumer", options_.consumer},
                    {"state", OperationStateToString(end.state)}}
                   .dump());
      break;
    } catch (const RedisError& e) {
      if (workers_stopping_) break;  // pending: another worker runs it again (at-least-once)
      log.warn(json{{"event", "store_write_failed"}, {"store", "redis"}, {"computation", job.computation_id},
                    {"error", ErrorText(e)}, {"retry_in_ms", backoff.count()}}
                   .dump());
      std::this_thread::sleep_for(backoff);
      backoff = std::min(backoff * 2, std::chrono::milliseconds(2000));
    }
  }
  if (computation) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      leased_entries_.erase(computation->id());
    }
    Finished(computation);
  }
}

}  // namespace pkbarrier::server
