// The distributed store (issue 13, `--store redis://…`): many API processes and many
// worker processes, on many machines, share one Redis. This is the Redis side only: what
// is stored under which key, the atomic steps (Lua scripts) and the event subscription;
// AnalysisService (analysis_service.h) decides when to call them.
//
// Data model (every key starts with "pkb:"):
//   pkb:seq                  INCR: operation and batch sequence numbers, cluster-wide
//   pkb:flight:{hash}        the id of the computation in flight for a result hash
//                            (single flight across processes; set by Submit, deleted when
//                            the computation ends or every operation on it was cancelled)
//   pkb:comp:{id}            hash: request (the canonical request JSON), hash, request_id,
//                            state (the snapshot JSON, operation_journal.h), rev (bumped
//                            on every state change), wanted (operations attached and not
//                            cancelled), cancel ("client" once no operation wants it),
//                            entry (its stream entry), done ("1"), finished_by (the worker
//                            whose end was recorded, or "cancel": ended while queued)
//   pkb:comp:{id}:ops        set: the ids of its operations
//   pkb:op:{id}              hash: record (id, sequence, request id, owner, creation time
//                            as JSON), computation (the id of the one it is attached to),
//                            own_end (its snapshot once its client cancelled it)
//   pkb:ops                  sorted set: operation ids by sequence (listing; the ids of
//                            expired operations are removed by the listing that meets them)
//   pkb:batch:{id}           a batch as JSON (its items' hashes and operation ids), for
//                            twice the operation TTL and a day
//   pkb:result:{hash}        hash: body, status, message — the result document by content
//                            hash, byte for byte as served
//   pkb:intermediate:{hash}  string: the core objects behind that result (end points, a
//                            dispersal result, a value function) as one blob
//                            (api/intermediate_codec.h), for analyses on any process that
//                            depend on them; the result TTL, renewed by each read
//   pkb:jobs                 stream, consumer group "workers": one entry per computation
//                            to run (field comp). A worker reads it with XREADGROUP, keeps
//                            its lease by resetting the entry's idle time (XCLAIM JUSTID,
//                            every lease/3), and the atomic end (Finish) acknowledges and
//                            deletes it; an entry idle longer than the lease — its
//                            worker died — is taken over by another worker (XAUTOCLAIM).
//   channel pkb:events       {"c": id, "rev": n, "state": …} on each computation change,
//                            {"op": id, "own_end": …} when a client cancels an operation
//   channel pkb:cancel       a computation id that no operation wants any more
// Done computations and their operations expire after the operation TTL; results after
// the result TTL, renewed by each read. Redis's own memory bound should evict nothing
// (maxmemory-policy noeviction: a full Redis refuses writes, which the service answers
// with 503), and its AOF keeps everything across a Redis restart (docker/compose.yaml).
//
// Failures: every call throws RedisError (redis_connection.h); Healthy() is false from an
// unreachable Redis until a command succeeds again.
//
// Thread-safe: commands take a connection from a pool (one per concurrent caller); the
// subscriber has its own connection and thread.
#ifndef PKBARRIER_SERVER_STORE_REDIS_CLUSTER_H_
#define PKBARRIER_SERVER_STORE_REDIS_CLUSTER_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "store/redis_connection.h"

namespace pkbarrier::server::store {

class RedisCluster {
 public:
  struct Options {
    std::chrono::milliseconds timeout{3000};  // connect and reply
    double operation_ttl_s = 3600.0;          // done computations and operations
    double result_ttl_s = 3600.0;             // results, from their last read
    std::size_t queue_capacity = 1024;        // computations queued (not running) at most
  };
  RedisCluster(RedisAddress address, Options options);
  ~RedisCluster();
  RedisCluster(const RedisCluster&) = delete;
  RedisCluster& operator=(const RedisCluster&) = delete;

  // Connects and creates the consumer group; throws RedisError (at startup: the caller
  // exits with a clear message).
  void Open();
  // Commands answer, and (once Subscribe was called) the event subscription is up: an API
  // node that missed events, or a worker that would miss a cancel, is not ready.
  bool Healthy() const { return healthy_.load() && (!subscribing_.load() || subscribed_.load()); }
  // A PING: true when Redis answers (and Healthy() is true again).
  bool Ping();
  const RedisAddress& address() const { return address_; }

  std::uint64_t NextSequence();

  // --- submission ---
  struct NewOperation {
    std::string op_id, computation_id;  // computation_id: the one to start if none is joinable
    std::string result_hash, request_json, request_id, owner;
    std::uint64_t sequence = 0;
    std::int64_t create_ms = 0;
    std::string queued_state;  // the snapshot JSON of a new computation
  };
  struct Placed {
    bool queue_full = false;      // nothing was written
    bool joined = false;          // attached to the computation in flight
    std::string computation_id;   // the one it is attached to
    std::string state;            // that computation's state (snapshot JSON)
    std::uint64_t rev = 0;
  };
  // Atomically: joins the computation in flight for the hash (not done, not cancelled),
  // or starts one and queues it (refused when the queue holds queue_capacity); stores the
  // operation.
  Placed PlaceOperation(const NewOperation& op);
  // Operations that fit in the queue beside `count` more computations.
  bool QueueHasRoomFor(std::size_t count);

  // --- reading ---
  struct StoredOperation {
    std::string id, computation_id, request_id, owner;
    std::uint64_t sequence = 0;
    std::int64_t create_ms = 0;
    std::optional<std::string> own_end;  // snapshot JSON
  };
  std::optional<StoredOperation> LoadOperation(const std::string& id);
  struct StoredComputation {
    std::string id, request_json, request_id, state;
    std::uint64_t rev = 0;
    bool cancelled = false;  // no operation wants it
    bool done = false;
  };
  std::optional<StoredComputation> LoadComputation(const std::string& id);
  // Operation ids with sequence > after, in sequence order, at most `limit`.
  std::vector<std::string> ListOperationIds(std::uint64_t after, std::size_t limit);
  void PutBatch(const std::string& id, const std::string& json);
  std::optional<std::string> LoadBatch(const std::string& id);

  // --- cancellation ---
  struct Cancelled {
    bool cancelled = false;            // false: it (or its computation) was already done
    bool computation_stopped = false;  // it was the last operation that wanted it
  };
  // Ends operation `op_id` with `own_end`; when no operation wants its computation any
  // more, the computation is cancelled: at once (`queued_cancelled_state`) if still
  // queued, else by a message on pkb:cancel to the worker running it.
  Cancelled CancelOperation(const std::string& op_id, const std::string& computation_id, const std::string& own_end,
                            const std::string& queued_cancelled_state);

  // --- workers ---
  struct Job {
    std::string entry_id;        // the stream entry
    std::string computation_id;
    bool reclaimed = false;      // taken over from a worker whose lease ran out
  };
  // An entry idle past `lease` (its worker died) if there is one, else the next new
  // entry, waiting up to `block` for it.
  std::optional<Job> NextJob(const std::string& consumer, std::chrono::milliseconds lease,
                             std::chrono::milliseconds block);
  // Renews the lease on `entry_ids` (resets their idle time).
  void KeepLeases(const std::string& consumer, const std::vector<std::string>& entry_ids);
  // A running computation's state (running, progress): written and published unless it
  // is done.
  void UpdateComputation(const std::string& computation_id, const std::string& state);
  // The computation's end, atomically: recorded and published when it is the first end
  // (kRecorded), ignored when another worker's end was recorded already (kDuplicate: a job
  // run to its end twice) or when it ended without a run — cancelled while queued — or
  // expired (kAlreadyEnded); in every case its queue entry is acknowledged and deleted.
  enum class Finish { kRecorded, kDuplicate, kAlreadyEnded };
  Finish FinishComputation(const std::string& computation_id, const std::string& state, const std::string& consumer,
                           const std::string& entry_id);
  // Acknowledges and deletes a queue entry that has nothing to run (its computation
  // expired or ended).
  void DropJob(const std::string& entry_id);

  // --- results (content addressed) ---
  struct StoredResult {
    std::string body, status, message;
  };
  std::optional<StoredResult> GetResult(const std::string& hash);  // renews its TTL
  void PutResult(const std::string& hash, const StoredResult& result);
  // The intermediates' blob of the result `hash` (renews its TTL), and its write.
  std::optional<std::string> GetIntermediate(const std::string& hash);
  void PutIntermediate(const std::string& hash, const std::string& blob);
  void EraseIntermediate(const std::string& hash);

  // --- events ---
  struct Listener {
    std::function<void(const std::string& computation_id, std::uint64_t rev, const std::string& state)> computation;
    std::function<void(const std::string& op_id, const std::string& own_end)> operation_ended;
    std::function<void(const std::string& computation_id)> cancel;
    // After the subscription was lost and is back: events may have been missed.
    std::function<void()> resubscribed;
  };
  // Starts the subscriber thread (once; it reconnects with backoff until Close()).
  void Subscribe(Listener listener);
  // Stops the subscriber. Idempotent.
  void Close();

  // Queue entries not yet acknowledged (XLEN: queued and running).
  std::size_t QueueLength();

 private:
  class Lease;
  friend class Lease;
  std::unique_ptr<RedisConnection> Take();
  void Give(std::unique_ptr<RedisConnection> c);
  // Runs `f` on a pooled connection; marks health.
  template <typename F>
  auto With(F&& f) -> decltype(f(std::declval<RedisConnection&>()));
  void SubscriberLoop();
  RedisReply Eval(RedisConnection& c, const std::string& script, const std::vector<std::string>& keys,
                  const std::vector<std::string>& args);

  const RedisAddress address_;
  const Options options_;
  std::atomic<bool> healthy_{false};
  std::atomic<bool> subscribing_{false}, subscribed_{false};

  std::mutex pool_mu_;
  std::vector<std::unique_ptr<RedisConnection>> idle_;

  std::mutex claim_mu_;
  std::string claim_cursor_ = "0-0";  // where the next XAUTOCLAIM goes on

  Listener listener_;
  std::thread subscriber_;
  std::atomic<bool> closing_{false};
};

}  // namespace pkbarrier::server::store

#endif  // PKBARRIER_SERVER_STORE_REDIS_CLUSTER_H_
