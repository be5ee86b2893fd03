// The analysis service behind the HTTP routes: content hashing, the result cache,
// single-flight (one Computation shared by the operations of identical requests in
// flight, operation.h), the operation store, the bounded queue, a fixed pool of numerical
// workers (separate from the HTTP threads), the deadline watchdog, TTL expiry, batches,
// cancellation and draining. No HTTP here.
//
// Nothing here but the cache holds a result: operations and batch items keep its hash
// and typed status, and readers take the document from the cache (ReadResult).
//
// Thread-safe: every public member function may be called from any thread. Owns its
// worker and watchdog threads; Shutdown() (or the destructor) joins them.
#ifndef PKBARRIER_SERVER_ANALYSIS_SERVICE_H_
#define PKBARRIER_SERVER_ANALYSIS_SERVICE_H_

#include <atomic>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>
#include <spdlog/logger.h>

#include "job_queue.h"
#include "metrics.h"
#include "operation.h"
#include "operation_store.h"
#include "pkbarrier/api/analysis.h"
#include "pkbarrier/api/batch.h"
#include "pkbarrier/api/resolved_analysis.h"
#include "pkbarrier/run_context.h"
#include "resource_ids.h"
#include "result_cache.h"
#include "store/operation_journal.h"
#include "store/redis_cluster.h"

namespace pkbarrier::server {

// The computation a worker runs (api::RunAnalysis in production; tests inject others).
using AnalysisFunction = std::function<api::AnalysisResult(const api::ResolvedAnalysis&, const RunContext&)>;
using Analysis = std::shared_ptr<const api::ResolvedAnalysis>;

struct ServiceOptions {
  int workers = 1;
  std::size_t queue_capacity = 1024;
  double operation_ttl_s = 3600.0;
  double deadline_s = 300.0;
  std::size_t cache_bytes = std::size_t{256} << 20;
  // What one run may cost (api/cost.h): the runtime guard's limits (RunLimits), and the size
  // of the document kept as the result; an operation past it fails with the over-budget
  // problem and keeps nothing.
  api::Budget budget;
  AnalysisFunction analyze;  // empty: api::RunAnalysis
  // The durable store's write-through (borrowed; it must outlive the service), or null:
  // operations live in memory only (--data-dir '').
  store::OperationJournal* journal = nullptr;
  // The distributed store (`--store redis://…`, borrowed; it must outlive the service), or
  // null. With one, the queue, the operations, the batches and the results live in Redis
  // (store/redis_cluster.h), shared by every process on it: the `workers` threads take
  // jobs from the Redis stream whoever submitted them (0: none, an API-only process), and
  // an operation submitted elsewhere is read from Redis and followed through its events
  // (a mirror, operation.h). The cache must then be a store::ClusterResultCache.
  store::RedisCluster* cluster = nullptr;
  // This process's consumer name in the stream's group (unique per process).
  std::string consumer;
  // How long a job's worker may stay silent before another worker takes the job over
  // (its lease, renewed every third of it while the job runs), seconds.
  double lease_s = 15.0;
  std::shared_ptr<spdlog::logger> logger;  // required
};

struct SubmitOutcome {
  // kJoined: a new operation attached to the computation of an identical request.
  // kResultsUnfetched: finished results that no client has read yet, with the predicted
  // results in flight, leave the cache no room for this one (`room` says how much).
  // kStoreUnavailable: the durable store could not write the operation, or cannot keep
  // results now (disk full, unwritable): nothing was accepted.
  enum class Kind { kCached, kQueued, kJoined, kQueueFull, kDraining, kResultsUnfetched, kStoreUnavailable };
  Kind kind = Kind::kQueued;
  std::string hash;
  ResultRoom room;  // kResultsUnfetched
  std::shared_ptr<const CachedResult> cached;  // kCached (for the answer only)
  std::shared_ptr<Operation> op;               // kQueued, kJoined
};

struct BatchItem {
  std::string hash;
  std::optional<Status> cached_status;  // a cache hit at submission: the result's status
  std::shared_ptr<Operation> op;        // otherwise: the item's own operation
  nlohmann::json params = nlohmann::json::object();  // its swept values {pointer: value} (api::BatchParameters)
};

struct Batch {
  std::string id;
  std::string owner;  // the owner id of the token that submitted it; "" without one
  std::uint64_t sequence = 0;
  WallClock::time_point create_time;
  std::vector<std::string> sweep_pointers;  // the sweep's JSON Pointers (none for a list of items)
  std::vector<BatchItem> items;
};

class AnalysisService {
 public:
  AnalysisService(ServiceOptions options, Metrics* metrics, std::unique_ptr<JobQueue> queue,
                  std::unique_ptr<OperationStore> store, std::unique_ptr<ResultCache> cache);
  ~AnalysisService();
  AnalysisService(const AnalysisService&) = delete;
  AnalysisService& operator=(const AnalysisService&) = delete;

  // Cache hit → kCached; an identical request in flight → kJoined (a new operation on
  // the same computation); else a new queued operation, or kQueueFull / kDraining /
  // kResultsUnfetched.
  //
  // Admission of a new computation (the backpressure that keeps every accepted result
  // until its first read, result_cache.h): the results held for their first reader, the
  // predicted results of the computations in flight (api::EstimateCost's output, reserved
  // from queueing to the end of the run) and this one's must fit in three quarters of the
  // cache's bound, the last quarter being kept for results already read (a result that
  // clients read again and again stays cached); otherwise kResultsUnfetched. When nothing is held or reserved a computation is always
  // admitted (a result larger than the whole cache is then computed and not kept, as
  // before). The cache can pass its bound by the prediction error of the results in flight
  // (their real size against the cost model's; bench/RESULTS.md).
  // `owner`: the submitting token's owner id (access_tokens.h), kept with the operation
  // (and in the durable store); "" without tokens.
  SubmitOutcome Submit(const Analysis& analysis, const std::string& request_id, const std::string& owner = {});
  // All items or none (kQueueFull / kDraining / kResultsUnfetched in `*refused`, with
  // `*room` for the last); returns the batch. `owner` as for Submit: the batch's and its
  // new operations'. `parameters`: the items' swept values (api::BatchParametersOf the
  // body; one entry per analysis, or none), kept with the batch for its summary.
  std::shared_ptr<Batch> SubmitBatch(const std::vector<Analysis>& analyses, const std::string& request_id,
                                     SubmitOutcome::Kind* refused, ResultRoom* room = nullptr,
                                     const std::string& owner = {}, const api::BatchParameters& parameters = {});

  // After a restart, before any submission: every operation the journal stored, done ones
  // as they ended, queued and running ones queued again (ServiceOptions::journal; nothing
  // without one). Throws store::StoreError when the store cannot be read.
  struct Recovered {
    std::size_t operations = 0;    // restored
    std::size_t requeued = 0;      // computations queued again
    std::vector<std::string> dropped;  // stored operations whose request this build refuses
  };
  Recovered RecoverOperations();

  // With the distributed store these read what another process submitted from Redis
  // (and throw store::RedisError when it cannot be reached: the HTTP layer answers 503).
  std::shared_ptr<Operation> GetOperation(const std::string& id);
  std::vector<std::shared_ptr<Operation>> ListOperations(std::uint64_t after, std::size_t limit);
  std::shared_ptr<Batch> GetBatch(const std::string& id);
  // The cached result of `hash` for a reader (it counts as a use: the LRU keeps it), or
  // nullptr when it is not (or no longer) cached.
  std::shared_ptr<const CachedResult> ReadResult(const std::string& hash) const;
  // The intermediate `slot` of the result `hash` for a reader (an export of a value
  // function, routes/result_exports.cc): not counted as a cache hit or miss; empty when it is
  // not (or no longer) kept.
  api::AnalysisIntermediates ReadIntermediates(const std::string& hash, api::IntermediateSlot slot) const;

  // Cancels `op` (Operation::Cancel: its computation stops when no other operation wants
  // it) and logs it.
  Operation::CancelOutcome CancelOperation(Operation& op, const std::string& request_id);
  // Cancels every operation of `batch` that is not done; returns how many.
  std::size_t CancelBatch(const Batch& batch, const std::string& request_id);

  // Readiness: false while draining, when the queue is full, or while the durable store
  // cannot keep results.
  bool Ready() const;
  bool draining() const { return draining_.load(); }
  // Refuse new work from now on (readiness → 503).
  void BeginDrain();
  // BeginDrain, wait up to `grace` for queued and running operations, cancel the rest,
  // then stop and join the workers. Idempotent.
  void Shutdown(Clock::duration grace);

  // Queued (with the distributed store: queued and running, cluster-wide).
  std::size_t QueueDepth() const;
  int BusyWorkers() const { return busy_.load(); }
  const ResultCache& cache() const { return *cache_; }
  spdlog::logger& logger() const { return *options_.logger; }

  // The distributed store's job counts, this process's (metrics): jobs whose end this
  // worker recorded; ends that found another worker's recorded already (a job run to
  // completion twice: 0 unless a lease ran out under a live worker); jobs taken over from a
  // worker whose lease ran out.
  std::size_t JobsFinished() const { return jobs_finished_.load(); }
  std::size_t JobsFinishedTwice() const { return jobs_finished_twice_.load(); }
  std::size_t JobsReclaimed() const { return jobs_reclaimed_.load(); }

 private:
  // A new operation on the in-flight computation of `analysis` (joined: true), or on a new
  // one (to be queued by the caller). Stored.
  std::shared_ptr<Operation> NewOperationLocked(const Analysis& analysis, const std::string& request_id,
                                                const std::string& owner, bool* joined);
  void CacheIntermediate(const api::ResolvedAnalysis& analysis, const api::AnalysisIntermediates& intermediates);
  void WorkerLoop();
  void RunOne(const std::shared_ptr<Computation>& op);
  void WatchdogLoop();
  void Finished(const std::shared_ptr<Computation>& op);
  // Undoes NewOperationLocked for operations whose computations could not be queued.
  void ForgetLocked(const std::vector<std::shared_ptr<Operation>>& created);
  // Whether `predicted` more result bytes fit beside the held and reserved ones (see
  // Submit); fills *room when they do not.
  bool RoomForResultsLocked(std::size_t predicted, ResultRoom* room) const;
  // Reserves a queued computation's predicted result bytes until Finished().
  void ReserveLocked(const Computation& computation, std::size_t predicted);
  // The journal's writes (no-ops without one). JournalAcceptedLocked: false (logged) when
  // the store refused the row; the others log a failure and go on (the operation then
  // runs again after a restart: at-least-once).
  bool JournalAcceptedLocked(const Operation& op);
  void JournalForgetLocked(const std::vector<std::shared_ptr<Operation>>& created);
  void JournalChanged(const Computation& computation);
  void JournalChanged(const Operation& op);

  // --- the distributed store (analysis_service_cluster.cc) ---
  bool clustered() const { return options_.cluster != nullptr; }
  SubmitOutcome SubmitToCluster(const Analysis& analysis, const std::string& request_id, const std::string& owner);
  // Places one new operation in Redis (joined or queued) with its local mirror; nullptr
  // when the queue is full. Throws store::RedisError.
  std::shared_ptr<Operation> PlaceInCluster(const Analysis& analysis, const std::string& request_id,
                                            const std::string& owner, bool* joined);
  std::shared_ptr<Batch> SubmitBatchToCluster(const std::vector<Analysis>& analyses, const std::string& request_id,
                                              SubmitOutcome::Kind* refused, const std::string& owner,
                                              const api::BatchParameters& parameters);
  // The local mirror of computation `id` at `state`/`rev`, made when there is none.
  std::shared_ptr<Computation> MirrorLocked(const std::string& id, const Analysis& analysis, const std::string& state,
                                            std::uint64_t rev);
  // Reads an operation submitted by any process from Redis (nullptr: none). Throws
  // store::RedisError.
  std::shared_ptr<Operation> LoadClusterOperation(const std::string& id);
  // Reads a mirror's state, and an operation's own end, from Redis again and applies what
  // is newer: after a registration, a refused cancel or a lost subscription, when events
  // may have been missed. Throw store::RedisError.
  void RefreshMirror(Computation& mirror);
  void RefreshOwnEnd(Operation& op);
  std::shared_ptr<Batch> LoadClusterBatch(const std::string& id);
  Operation::CancelOutcome CancelInCluster(Operation& op, const std::string& request_id);
  void StartClusterEvents();
  void ResyncMirrors();
  void ClusterWorkerLoop();
  // Runs the job's computation and records its end (retrying while Redis is down, until
  // the service stops: then the job stays pending and another worker takes it over).
  void RunClusterJob(const store::RedisCluster::Job& job);
  void PublishClusterState(const Computation& computation);
  void KeepClusterLeases();
  void LeaseKeeperLoop();  // KeepClusterLeases and the readiness probe, until the stop

  ServiceOptions options_;
  std::function<api::AnalysisResult(const api::ResolvedAnalysis&, const RunContext&, const api::AnalysisIntermediates&,
                                    api::AnalysisIntermediates*)>
      analyze_with_;
  Metrics* metrics_;
  std::unique_ptr<JobQueue> queue_;
  std::unique_ptr<OperationStore> store_;
  std::unique_ptr<ResultCache> cache_;

  mutable std::mutex mu_;  // computations_, inflight_, running_, batches_, reserved_, sequence_
  // Computations not finished (queued or running), by id: the queue's jobs.
  std::unordered_map<std::string, std::shared_ptr<Computation>> computations_;
  std::unordered_map<std::string, std::shared_ptr<Computation>> inflight_;  // hash → the joinable one
  std::set<std::shared_ptr<Computation>> running_;
  std::map<std::string, std::shared_ptr<Batch>> batches_;
  std::unordered_map<std::string, std::size_t> reserved_;  // computation id → its predicted result bytes
  std::size_t reserved_bytes_ = 0;                         // their sum
  std::uint64_t sequence_ = 0;
  // The distributed store's: mirrors by computation id (those of operations this process
  // has read), and the stream entry of each job this process runs (for its lease).
  std::unordered_map<std::string, std::weak_ptr<Computation>> mirrors_;
  std::unordered_map<std::string, std::string> leased_entries_;  // computation id → entry id
  std::atomic<std::size_t> jobs_finished_{0}, jobs_finished_twice_{0}, jobs_reclaimed_{0};

  std::atomic<bool> draining_{false};
  std::atomic<bool> workers_stopping_{false};  // Shutdown joins the workers: no more retries
  std::atomic<int> busy_{0};
  std::vector<std::thread> workers_;
  std::thread watchdog_;
  std::thread lease_keeper_;  // with the distributed store
  std::mutex stop_mu_;
  std::condition_variable stop_cv_;
  bool stopping_ = false;
  std::once_flag shutdown_once_;
};

// Registers the values the service keeps on `metrics`, read at scrape time: gauges (queue
// depth, busy workers, cache bytes) and counters (cache hits and misses, which include a
// partition's look-ups of its dependencies).
// `service` must outlive the metrics' use.
void RegisterServiceMetrics(Metrics* metrics, const AnalysisService& service);

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_ANALYSIS_SERVICE_H_
