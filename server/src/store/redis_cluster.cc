#include "store/redis_cluster.h"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

namespace pkbarrier::server::store {
namespace {

using nlohmann::json;

const char kJobs[] = "pkb:jobs";
const char kGroup[] = "workers";
const char kEvents[] = "pkb:events";
const char kCancelChannel[] = "pkb:cancel";

std::string CompKey(const std::string& id) { return "pkb:comp:" + id; }
std::string OpKey(const std::string& id) { return "pkb:op:" + id; }

// Seconds for EXPIRE, at least 1.
std::string TtlArg(double seconds) { return std::to_string(std::max<long long>(1, std::llround(seconds))); }

// Expires a done computation, its operation set and its operations (ARGV ttl); a Lua
// fragment shared by the scripts that end a computation. Expects `ck` and `ttl`.
const char kExpireDone[] = R"(
  redis.call('EXPIRE', ck, ttl)
  redis.call('EXPIRE', ck .. ':ops', ttl)
  for _, op in ipairs(redis.call('SMEMBERS', ck .. ':ops')) do redis.call('EXPIRE', 'pkb:op:' .. op, ttl) end
)";

// KEYS[1] flight key. ARGV: 1 new computation id, 2 request, 3 hash, 4 request id,
// 5 queued state, 6 op id, 7 op record, 8 sequence, 9 queue capacity.
// Returns {computation id, joined (1/0) or -1 when the queue is full, state, rev}.
const char kPlaceScript[] = R"(
local cur = redis.call('GET', KEYS[1])
if cur then
  local ck = 'pkb:comp:' .. cur
  if redis.call('EXISTS', ck) == 1 and not redis.call('HGET', ck, 'cancel') and not redis.call('HGET', ck, 'done') then
    redis.call('HINCRBY', ck, 'wanted', 1)
    redis.call('SADD', ck .. ':ops', ARGV[6])
    redis.call('HSET', 'pkb:op:' .. ARGV[6], 'record', ARGV[7], 'computation', cur)
    redis.call('ZADD', 'pkb:ops', ARGV[8], ARGV[6])
    return {cur, 1, redis.call('HGET', ck, 'state'), redis.call('HGET', ck, 'rev')}
  end
end
local pending = 0
if redis.call('EXISTS', 'pkb:jobs') == 1 then pending = redis.call('XPENDING', 'pkb:jobs', 'workers')[1] end
if redis.call('XLEN', 'pkb:jobs') - pending >= tonumber(ARGV[9]) then return {'', -1, '', 0} end
local ck = 'pkb:comp:' .. ARGV[1]
redis.call('HSET', ck, 'request', ARGV[2], 'hash', ARGV[3], 'request_id', ARGV[4], 'state', ARGV[5], 'rev', 1,
           'wanted', 1)
redis.call('SET', KEYS[1], ARGV[1])
redis.call('SADD', ck .. ':ops', ARGV[6])
redis.call('HSET', 'pkb:op:' .. ARGV[6], 'record', ARGV[7], 'computation', ARGV[1])
redis.call('ZADD', 'pkb:ops', ARGV[8], ARGV[6])
redis.call('HSET', ck, 'entry', redis.call('XADD', 'pkb:jobs', '*', 'comp', ARGV[1]))
return {ARGV[1], 0, ARGV[5], 1}
)";

// ARGV: 1 op id, 2 computation id, 3 own end, 4 the computation's state if cancelled
// while queued, 5 ttl. Returns {cancelled, computation stopped}.
const std::string kCancelScript = std::string(R"(
local ok = 'pkb:op:' .. ARGV[1]
local ck = 'pkb:comp:' .. ARGV[2]
local ttl = ARGV[5]
if redis.call('EXISTS', ck) == 0 or redis.call('HEXISTS', ok, 'own_end') == 1 or redis.call('HGET', ck, 'done') then
  return {0, 0}
end
redis.call('HSET', ok, 'own_end', ARGV[3])
redis.call('EXPIRE', ok, ttl)
redis.call('PUBLISH', 'pkb:events', cjson.encode({op = ARGV[1], own_end = ARGV[3]}))
if redis.call('HINCRBY', ck, 'wanted', -1) > 0 then return {1, 0} end
redis.call('HSET', ck, 'cancel', 'client')
local h = redis.call('HGET', ck, 'hash')
if h and redis.call('GET', 'pkb:flight:' .. h) == ARGV[2] then redis.call('DEL', 'pkb:flight:' .. h) end
local st = cjson.decode(redis.call('HGET', ck, 'state'))
if st.state == 'queued' then
  -- Out of the queue at once, so that it no longer counts against its capacity (a worker
  -- that already read it finds it done and drops it).
  local entry = redis.call('HGET', ck, 'entry')
  if entry then redis.call('XDEL', 'pkb:jobs', entry) end
  redis.call('HSET', ck, 'state', ARGV[4], 'done', '1', 'finished_by', 'cancel')
  local rev = redis.call('HINCRBY', ck, 'rev', 1)
)") + kExpireDone + R"(
  redis.call('PUBLISH', 'pkb:events', cjson.encode({c = ARGV[2], rev = rev, state = ARGV[4]}))
end
redis.call('PUBLISH', 'pkb:cancel', ARGV[2])
return {1, 1}
)";

// ARGV: 1 computation id, 2 state. Not after its end.
const char kUpdateScript[] = R"(
local ck = 'pkb:comp:' .. ARGV[1]
if redis.call('EXISTS', ck) == 0 or redis.call('HGET', ck, 'done') then return 0 end
redis.call('HSET', ck, 'state', ARGV[2])
local rev = redis.call('HINCRBY', ck, 'rev', 1)
redis.call('PUBLISH', 'pkb:events', cjson.encode({c = ARGV[1], rev = rev, state = ARGV[2]}))
return 1
)";

// ARGV: 1 computation id, 2 state, 3 consumer, 4 entry id, 5 ttl. Returns 1 when this
// end was recorded, 0 when another worker's end was (a duplicate run), 2 when the
// computation had ended without a run (cancelled while queued) or expired.
const std::string kFinishScript = std::string(R"(
local ck = 'pkb:comp:' .. ARGV[1]
local ttl = ARGV[5]
redis.call('XACK', 'pkb:jobs', 'workers', ARGV[4])
redis.call('XDEL', 'pkb:jobs', ARGV[4])
if redis.call('EXISTS', ck) == 0 then return 2 end
local by = redis.call('HGET', ck, 'finished_by')
if by then
  if by == 'cancel' then return 2 end
  return 0
end
redis.call('HSET', ck, 'state', ARGV[2], 'done', '1', 'finished_by', ARGV[3])
local rev = redis.call('HINCRBY', ck, 'rev', 1)
local h = redis.call('HGET', ck, 'hash')
if h and redis.call('GET', 'pkb:flight:' .. h) == ARGV[1] then redis.call('DEL', 'pkb:flight:' .. h) end
)") + kExpireDone + R"(
redis.call('PUBLISH', 'pkb:events', cjson.encode({c = ARGV[1], rev = rev, state = ARGV[2]}))
return 1
)";

// ARGV: 1 sequence to list after (exclusive), 2 limit. The ids of live operations in
// sequence order; the ids of expired ones are removed from pkb:ops on the way (at most 20
// rounds of 2 × limit per call, so one call's work is bounded; a later call goes on).
const char kListScript[] = R"(
local out, cursor, limit = {}, '(' .. ARGV[1], tonumber(ARGV[2])
for round = 1, 20 do
  local page = redis.call('ZRANGEBYSCORE', 'pkb:ops', cursor, '+inf', 'WITHSCORES', 'LIMIT', 0, 2 * limit)
  if #page == 0 then break end
  for i = 1, #page, 2 do
    cursor = '(' .. page[i + 1]
    if redis.call('EXISTS', 'pkb:op:' .. page[i]) == 1 then
      out[#out + 1] = page[i]
      if #out == limit then return out end
    else
      redis.call('ZREM', 'pkb:ops', page[i])
    end
  end
end
return out
)";

std::optional<RedisCluster::Job> JobFromEntry(const RedisReply& entry, bool reclaimed) {
  // [id, [field, value, ...]]
  if (entry.elements.size() < 2) return std::nullopt;
  RedisCluster::Job job;
  job.entry_id = entry.elements[0].Text();
  job.reclaimed = reclaimed;
  const auto& fields = entry.elements[1].elements;
  for (std::size_t i = 0; i + 1 < fields.size(); i += 2) {
    if (fields[i].Text() == "comp") job.computation_id = fields[i + 1].Text();
  }
  return job;
}

}  // namespace

// A pooled connection, given back when it goes out of scope unless it failed.
class RedisCluster::Lease {
 public:
  explicit Lease(RedisCluster& cluster) : cluster_(cluster), c_(cluster.Take()) {}
  ~Lease() {
    if (c_->connected()) cluster_.Give(std::move(c_));
  }
  RedisConnection& operator*() { return *c_; }

 private:
  RedisCluster& cluster_;
  std::unique_ptr<RedisConnection> c_;
};

RedisCluster::RedisCluster(RedisAddress address, Options options)
    : address_(std::move(address)), options_(options) {}

RedisCluster::~RedisCluster() { Close(); }

std::unique_ptr<RedisConnection> RedisCluster::Take() {
  {
    std::lock_guard<std::mutex> lock(pool_mu_);
    if (!idle_.empty()) {
      auto c = std::move(idle_.back());
      idle_.pop_back();
      return c;
    }
  }
  return std::make_unique<RedisConnection>(address_, options_.timeout);
}

void RedisCluster::Give(std::unique_ptr<RedisConnection> c) {
  std::lock_guard<std::mutex> lock(pool_mu_);
  if (idle_.size() < 16) idle_.push_back(std::move(c));
}

template <typename F>
auto RedisCluster::With(F&& f) -> decltype(f(std::declval<RedisConnection&>())) {
  Lease lease(*this);
  try {
    if constexpr (std::is_void_v<decltype(f(*lease))>) {
      f(*lease);
      healthy_ = true;
    } else {
      auto out = f(*lease);
      healthy_ = true;
      return out;
    }
  } catch (const RedisError& e) {
    if (e.kind() == RedisError::Kind::kUnreachable) {
      healthy_ = false;
      // The idle connections are to the same Redis: after a restart each would fail one
      // command; the next commands connect afresh instead.
      std::lock_guard<std::mutex> lock(pool_mu_);
      idle_.clear();
    } else if (e.kind() == RedisError::Kind::kAuth) {
      healthy_ = false;
    }
    throw;
  }
}

RedisReply RedisCluster::Eval(RedisConnection& c, const std::string& script, const std::vector<std::string>& keys,
                              const std::vector<std::string>& args) {
  std::vector<std::string> command = {"EVAL", script, std::to_string(keys.size())};
  command.insert(command.end(), keys.begin(), keys.end());
  command.insert(command.end(), args.begin(), args.end());
  return c.Command(command);
}

void RedisCluster::Open() {
  With([](RedisConnection& c) {
    try {
      c.Command({"XGROUP", "CREATE", kJobs, kGroup, "0", "MKSTREAM"});
    } catch (const RedisError& e) {
      if (e.kind() != RedisError::Kind::kReply || std::string(e.what()).find("BUSYGROUP") == std::string::npos) throw;
    }
  });
}

bool RedisCluster::Ping() {
  try {
    With([](RedisConnection& c) { c.Command({"PING"}); });
    return true;
  } catch (const RedisError&) {
    return false;
  }
}

std::uint64_t RedisCluster::NextSequence() {
  return With([](RedisConnection& c) { return static_cast<std::uint64_t>(c.Command({"INCR", "pkb:seq"}).integer); });
}

RedisCluster::Placed RedisCluster::PlaceOperation(const NewOperation& op) {
  const std::string record = json{{"id", op.op_id},
                                  {"sequence", op.sequence},
                                  {"request_id", op.request_id},
                                  {"owner", op.owner},
                                  {"create_ms", op.create_ms}}
                                 .dump();
  return With([&](RedisConnection& c) {
    const RedisReply r = Eval(c, kPlaceScript, {"pkb:flight:" + op.result_hash},
                              {op.computation_id, op.request_json, op.result_hash, op.request_id, op.queued_state,
                               op.op_id, record, std::to_string(op.sequence), std::to_string(options_.queue_capacity)});
    Placed out;
    if (r.elements.size() < 4) throw RedisError(RedisError::Kind::kReply, "placing an operation: a malformed reply");
    if (r.elements[1].integer < 0) {
      out.queue_full = true;
      return out;
    }
    out.computation_id = r.elements[0].Text();
    out.joined = r.elements[1].integer == 1;
    out.state = r.elements[2].Text();
    out.rev = static_cast<std::uint64_t>(std::stoull(r.elements[3].Text().empty() ? "0" : r.elements[3].Text()));
    return out;
  });
}

bool RedisCluster::QueueHasRoomFor(std::size_t count) {
  return With([&](RedisConnection& c) {
    const auto replies = c.Pipeline({{"XLEN", kJobs}, {"XPENDING", kJobs, kGroup}});
    const long long pending = replies[1].elements.empty() ? 0 : replies[1].elements[0].integer;
    return static_cast<std::size_t>(std::max(0LL, replies[0].integer - pending)) + count <= options_.queue_capacity;
  });
}

std::size_t RedisCluster::QueueLength() {
  return With([](RedisConnection& c) { return static_cast<std::size_t>(c.Command({"XLEN", kJobs}).integer); });
}

std::optional<RedisCluster::StoredOperation> RedisCluster::LoadOperation(const std::string& id) {
  return With([&](RedisConnection& c) -> std::optional<StoredOperation> {
    const RedisReply r = c.Command({"HMGET", OpKey(id), "record", "own_end", "computation"});
    if (r.elements.size() < 3 || r.elements[0].nil() || r.elements[2].nil()) return std::nullopt;
    const json record = json::parse(r.elements[0].str, nullptr, false);
    if (!record.is_object()) return std::nullopt;
    StoredOperation out;
    out.id = id;
    out.computation_id = r.elements[2].Text();  // the one it was placed on (joined or new)
    out.request_id = record.value("request_id", "");
    out.owner = record.value("owner", "");
    out.sequence = record.value("sequence", std::uint64_t{0});
    out.create_ms = record.value("create_ms", std::int64_t{0});
    if (!r.elements[1].nil()) out.own_end = r.elements[1].str;
    return out;
  });
}

std::optional<RedisCluster::StoredComputation> RedisCluster::LoadComputation(const std::string& id) {
  return With([&](RedisConnection& c) -> std::optional<StoredComputation> {
    const RedisReply r = c.Command({"HMGET", CompKey(id), "request", "request_id", "state", "rev", "cancel", "done"});
    if (r.elements.size() < 6 || r.elements[0].nil()) return std::nullopt;
    StoredComputation out;
    out.id = id;
    out.request_json = r.elements[0].str;
    out.request_id = r.elements[1].Text();
    out.state = r.elements[2].Text();
    out.rev = r.elements[3].nil() ? 0 : std::stoull(r.elements[3].Text());
    out.cancelled = !r.elements[4].nil();
    out.done = !r.elements[5].nil();
    return out;
  });
}

std::vector<std::string> RedisCluster::ListOperationIds(std::uint64_t after, std::size_t limit) {
  return With([&](RedisConnection& c) {
    const RedisReply r = Eval(c, kListScript, {}, {std::to_string(after), std::to_string(limit)});
    std::vector<std::string> ids;
    for (const RedisReply& e : r.elements) ids.push_back(e.Text());
    return ids;
  });
}

void RedisCluster::PutBatch(const std::string& id, const std::string& text) {
  With([&](RedisConnection& c) {
    // Its operations outlive it by no more than their TTL after their end: a day beyond
    // twice the TTL covers a batch whose items waited in the queue and ran long.
    c.Command({"SET", "pkb:batch:" + id, text, "EX", TtlArg(options_.operation_ttl_s * 2 + 86400)});
  });
}

std::optional<std::string> RedisCluster::LoadBatch(const std::string& id) {
  return With([&](RedisConnection& c) -> std::optional<std::string> {
    const RedisReply r = c.Command({"GET", "pkb:batch:" + id});
    if (r.nil()) return std::nullopt;
    return r.str;
  });
}

RedisCluster::Cancelled RedisCluster::CancelOperation(const std::string& op_id, const std::string& computation_id,
                                                      const std::string& own_end,
                                                      const std::string& queued_cancelled_state) {
  return With([&](RedisConnection& c) {
    const RedisReply r = Eval(c, kCancelScript, {},
                              {op_id, computation_id, own_end, queued_cancelled_state, TtlArg(options_.operation_ttl_s)});
    Cancelled out;
    if (r.elements.size() >= 2) {
      out.cancelled = r.elements[0].integer == 1;
      out.computation_stopped = r.elements[1].integer == 1;
    }
    return out;
  });
}

std::optional<RedisCluster::Job> RedisCluster::NextJob(const std::string& consumer, std::chrono::milliseconds lease,
                                                       std::chrono::milliseconds block) {
  return With([&](RedisConnection& c) -> std::optional<Job> {
    // [next cursor, [entries], [deleted ids]]. XAUTOCLAIM looks at a bounded number of
    // pending entries per call (10 × COUNT): the cursor goes on where the last call ended,
    // so every pending entry is looked at within a few calls, however many run.
    std::string cursor;
    {
      std::lock_guard<std::mutex> lock(claim_mu_);
      cursor = claim_cursor_;
    }
    const RedisReply claimed = c.Command(
        {"XAUTOCLAIM", kJobs, kGroup, consumer, std::to_string(lease.count()), cursor, "COUNT", "1"});
    if (!claimed.elements.empty()) {
      std::lock_guard<std::mutex> lock(claim_mu_);
      claim_cursor_ = claimed.elements[0].Text().empty() ? "0-0" : claimed.elements[0].Text();
    }
    if (claimed.elements.size() >= 2) {
      for (const RedisReply& entry : claimed.elements[1].elements) {
        if (auto job = JobFromEntry(entry, true)) return job;
      }
    }
    const RedisReply r = c.Command({"XREADGROUP", "GROUP", kGroup, consumer, "COUNT", "1", "BLOCK",
                                    std::to_string(block.count()), "STREAMS", kJobs, ">"});
    // [[stream, [entries]]]
    if (r.nil() || r.elements.empty() || r.elements[0].elements.size() < 2) return std::nullopt;
    for (const RedisReply& entry : r.elements[0].elements[1].elements) {
      if (auto job = JobFromEntry(entry, false)) return job;
    }
    return std::nullopt;
  });
}

void RedisCluster::KeepLeases(const std::string& consumer, const std::vector<std::string>& entry_ids) {
  if (entry_ids.empty()) return;
  std::vector<std::string> command = {"XCLAIM", kJobs, kGroup, consumer, "0"};
  command.insert(command.end(), entry_ids.begin(), entry_ids.end());
  command.push_back("JUSTID");
  With([&](RedisConnection& c) { c.Command(command); });
}

void RedisCluster::UpdateComputation(const std::string& computation_id, const std::string& state) {
  With([&](RedisConnection& c) { Eval(c, kUpdateScript, {}, {computation_id, state}); });
}

RedisCluster::Finish RedisCluster::FinishComputation(const std::string& computation_id, const std::string& state,
                                                     const std::string& consumer, const std::string& entry_id) {
  return With([&](RedisConnection& c) {
    const long long r =
        Eval(c, kFinishScript, {}, {computation_id, state, consumer, entry_id, TtlArg(options_.operation_ttl_s)})
            .integer;
    return r == 1 ? Finish::kRecorded : r == 0 ? Finish::kDuplicate : Finish::kAlreadyEnded;
  });
}

void RedisCluster::DropJob(const std::string& entry_id) {
  With([&](RedisConnection& c) { c.Pipeline({{"XACK", kJobs, kGroup, entry_id}, {"XDEL", kJobs, entry_id}}); });
}

std::optional<RedisCluster::StoredResult> RedisCluster::GetResult(const std::string& hash) {
  return With([&](RedisConnection& c) -> std::optional<StoredResult> {
    const std::string key = "pkb:result:" + hash;
    const auto replies = c.Pipeline({{"HMGET", key, "body", "status", "message"},
                                     {"EXPIRE", key, TtlArg(options_.result_ttl_s)}});
    const RedisReply& r = replies[0];
    if (r.elements.size() < 3 || r.elements[0].nil()) return std::nullopt;
    return StoredResult{r.elements[0].str, r.elements[1].Text(), r.elements[2].Text()};
  });
}

void RedisCluster::PutResult(const std::string& hash, const StoredResult& result) {
  With([&](RedisConnection& c) {
    const std::string key = "pkb:result:" + hash;
    c.Pipeline({{"HSET", key, "body", result.body, "status", result.status, "message", result.message},
                {"EXPIRE", key, TtlArg(options_.result_ttl_s)}});
  });
}

std::optional<std::string> RedisCluster::GetIntermediate(const std::string& hash) {
  return With([&](RedisConnection& c) -> std::optional<std::string> {
    const std::string key = "pkb:intermediate:" + hash;
    const auto replies = c.Pipeline({{"GET", key}, {"EXPIRE", key, TtlArg(options_.result_ttl_s)}});
    if (replies[0].nil()) return std::nullopt;
    return replies[0].str;
  });
}

void RedisCluster::PutIntermediate(const std::string& hash, const std::string& blob) {
  With([&](RedisConnection& c) { c.Command({"SET", "pkb:intermediate:" + hash, blob, "EX", TtlArg(options_.result_ttl_s)}); });
}

void RedisCluster::EraseIntermediate(const std::string& hash) {
  With([&](RedisConnection& c) { c.Command({"DEL", "pkb:intermediate:" + hash}); });
}

void RedisCluster::Subscribe(Listener listener) {
  if (subscriber_.joinable()) return;
  listener_ = std::move(listener);
  subscribing_ = true;
  subscriber_ = std::thread([this] { SubscriberLoop(); });
}

void RedisCluster::Close() {
  closing_ = true;
  if (subscriber_.joinable()) subscriber_.join();
}

void RedisCluster::SubscriberLoop() {
  using SteadyClock = std::chrono::steady_clock;
  RedisConnection c(address_, options_.timeout);
  auto backoff = std::chrono::milliseconds(100);
  while (!closing_) {
    try {
      c.Send({"SUBSCRIBE", kEvents, kCancelChannel});
      int confirmed = 0;
      // Liveness: after 2 s without a message a PING, which must be answered within 3 s,
      // else the connection is taken as lost (a half-open one would be silent forever).
      SteadyClock::time_point last_heard = SteadyClock::now(), ping_sent{};
      bool pinged = false;
      while (!closing_) {
        const auto pushed = c.NextPushed(std::chrono::milliseconds(200));
        const SteadyClock::time_point now = SteadyClock::now();
        if (!pushed) {
          if (!pinged && now - last_heard > std::chrono::seconds(2)) {
            c.Send({"PING"});
            pinged = true;
            ping_sent = now;
          } else if (pinged && now - ping_sent > std::chrono::seconds(3)) {
            throw RedisError(RedisError::Kind::kUnreachable, "the subscription stopped answering");
          }
          continue;
        }
        last_heard = now;
        pinged = false;
        if (pushed->elements.empty()) continue;
        const std::string kind = pushed->elements[0].Text();
        if (kind == "subscribe" && ++confirmed == 2) {
          // Subscribed to both channels: what was missed before now is read back.
          subscribed_ = true;
          backoff = std::chrono::milliseconds(100);
          if (listener_.resubscribed) listener_.resubscribed();
          continue;
        }
        if (kind != "message" || pushed->elements.size() < 3) continue;  // a pong, a confirmation
        const std::string channel = pushed->elements[1].Text();
        const std::string& payload = pushed->elements[2].str;
        if (channel == kCancelChannel) {
          if (listener_.cancel) listener_.cancel(payload);
          continue;
        }
        const json event = json::parse(payload, nullptr, false);
        if (!event.is_object()) continue;
        if (event.contains("c") && listener_.computation) {
          listener_.computation(event.value("c", ""), event.value("rev", std::uint64_t{0}), event.value("state", ""));
        } else if (event.contains("op") && listener_.operation_ended) {
          listener_.operation_ended(event.value("op", ""), event.value("own_end", ""));
        }
      }
    } catch (const RedisError&) {
      c.Drop();
      subscribed_ = false;
      for (auto waited = std::chrono::milliseconds(0); waited < backoff && !closing_;
           waited += std::chrono::milliseconds(50)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      backoff = std::min(backoff * 2, std::chrono::milliseconds(2000));
    }
  }
}

}  // namespace pkbarrier::server::store
