// The distributed store's Redis layer (server/src/store/redis_*) against a real
// redis-server on a free loopback port (tests/support/redis_process.h), no HTTP: the
// `--store` URL, the snapshot codec, and the atomic steps — join or start, the queue's
// capacity, the last cancel, the first recorded end, a lease that runs out — that the
// multi-process test (tests/cli/cluster_serve_test.cc) relies on. Skipped, saying so, only
// where redis-server is missing.
#include <chrono>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "store/operation_journal.h"
#include "store/redis_cluster.h"
#include "store/redis_connection.h"
#include "support/redis_process.h"

namespace pkbarrier::server::store {
namespace {

using pkbarrier::testing::RedisProcess;
using namespace std::chrono_literals;

TEST(RedisUrl, ReadsHostPortDatabaseAndCredentials) {
  auto a = ParseRedisUrl("redis://10.0.0.7:6380/3");
  ASSERT_TRUE(a) << a.error();
  EXPECT_EQ(a.value().host, "10.0.0.7");
  EXPECT_EQ(a.value().port, 6380);
  EXPECT_EQ(a.value().database, 3);
  EXPECT_TRUE(a.value().password.empty());
  auto d = ParseRedisUrl("redis://cache");
  ASSERT_TRUE(d);
  EXPECT_EQ(d.value().port, 6379);
  EXPECT_EQ(d.value().database, 0);
  auto u = ParseRedisUrl("redis://pkb:s%40cret@h:1");
  ASSERT_TRUE(u);
  EXPECT_EQ(u.value().user, "pkb");
  EXPECT_EQ(u.value().password, "s@cret");
  EXPECT_EQ(u.value().Redacted(), "redis://pkb:***@h:1/0");
  auto p = ParseRedisUrl("redis://:only-password@h:1");
  ASSERT_TRUE(p);
  EXPECT_TRUE(p.value().user.empty());
  EXPECT_EQ(p.value().password, "only-password");
  auto bare = ParseRedisUrl("redis://only-password@h:1");
  ASSERT_TRUE(bare);
  EXPECT_EQ(bare.value().password, "only-password");
  EXPECT_TRUE(bare.value().user.empty());
}

TEST(RedisUrl, RefusesWhatIsNotARedisUrlNamingTheRule) {
  EXPECT_NE(ParseRedisUrl("http://h:1").error().find("redis://"), std::string::npos);
  EXPECT_NE(ParseRedisUrl("redis://h:0").error().find("port"), std::string::npos);
  EXPECT_NE(ParseRedisUrl("redis://h:99999").error().find("port"), std::string::npos);
  EXPECT_NE(ParseRedisUrl("redis://h:1/16").error().find("database"), std::string::npos);
  EXPECT_NE(ParseRedisUrl("redis://h:1/x").error().find("database"), std::string::npos);
  EXPECT_NE(ParseRedisUrl("redis://:1").error().find("host"), std::string::npos);
  EXPECT_NE(ParseRedisUrl("redis://a:%zz@h").error().find("escape"), std::string::npos);
}

TEST(SnapshotJson, RoundTripsEveryStateWithItsErrorAndTimes) {
  OperationSnapshot s;
  s.state = OperationState::kFailed;
  s.progress = 0.25;
  s.started = true;
  s.create_time = WallClock::time_point(std::chrono::milliseconds(1'700'000'000'000));
  s.start_time = s.create_time + 1500ms;
  s.end_time = s.create_time + 4000ms;
  api::OverBudget over;
  over.resource = api::Resource::kWork;
  over.figure = 12.5;
  over.budget = 10;
  over.basis = "steps";
  s.error = OperationError{OperationError::Reason::kOverBudget, 0.0, "req", over};
  const OperationSnapshot back = OperationSnapshotFromJson(OperationSnapshotToJson(s));
  EXPECT_EQ(back.state, OperationState::kFailed);
  EXPECT_DOUBLE_EQ(back.progress, 0.25);
  EXPECT_TRUE(back.started);
  EXPECT_EQ(back.create_time, s.create_time);
  EXPECT_EQ(back.start_time, s.start_time);
  EXPECT_EQ(back.end_time, s.end_time);
  ASSERT_TRUE(back.error);
  EXPECT_EQ(back.error->reason, OperationError::Reason::kOverBudget);
  ASSERT_TRUE(back.error->over_budget);
  EXPECT_DOUBLE_EQ(back.error->over_budget->figure, 12.5);

  OperationSnapshot ok;
  ok.state = OperationState::kSucceeded;
  ok.result_status = Status::kNoSolution;
  ok.end_time = WallClock::now();
  const OperationSnapshot ok_back = OperationSnapshotFromJson(OperationSnapshotToJson(ok));
  EXPECT_EQ(ok_back.state, OperationState::kSucceeded);
  ASSERT_TRUE(ok_back.result_status);
  EXPECT_EQ(*ok_back.result_status, Status::kNoSolution);
  EXPECT_FALSE(ok_back.error);
  // What this build cannot read is a failure, never a silent success.
  const OperationSnapshot junk = OperationSnapshotFromJson(R"({"state":"exploded"})");
  EXPECT_EQ(junk.state, OperationState::kFailed);
  EXPECT_TRUE(junk.error);
}

class RedisClusterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    PKB_SKIP_WITHOUT_REDIS();
    ASSERT_TRUE(redis_.Start());
    auto address = ParseRedisUrl(redis_.Url());
    ASSERT_TRUE(address);
    RedisCluster::Options options;
    options.queue_capacity = 2;
    cluster_ = std::make_unique<RedisCluster>(address.value(), options);
    cluster_->Open();
  }

  RedisCluster::NewOperation Op(const std::string& id, const std::string& hash) {
    RedisCluster::NewOperation n;
    n.op_id = n.computation_id = id;
    n.result_hash = hash;
    n.request_json = R"({"kind":"endpoints"})";
    n.sequence = cluster_->NextSequence();
    n.queued_state = OperationSnapshotToJson(OperationSnapshot{});
    return n;
  }
  std::string Cancelled() {
    OperationSnapshot s;
    s.state = OperationState::kCancelled;
    s.error = OperationError{OperationError::Reason::kCancelledBeforeStart, 0.0, {}};
    return OperationSnapshotToJson(s);
  }

  RedisProcess redis_;
  std::unique_ptr<RedisCluster> cluster_;
};

TEST_F(RedisClusterTest, IdenticalRequestsJoinOneComputationAndTheQueueHasACapacity) {
  const auto first = cluster_->PlaceOperation(Op("op1", "h1"));
  EXPECT_FALSE(first.joined);
  EXPECT_EQ(first.computation_id, "op1");
  const auto second = cluster_->PlaceOperation(Op("op2", "h1"));
  EXPECT_TRUE(second.joined);
  EXPECT_EQ(second.computation_id, "op1");
  EXPECT_TRUE(cluster_->PlaceOperation(Op("op3", "h2")).computation_id == "op3");
  // Two computations queued: a third new one is refused and nothing of it is written.
  EXPECT_TRUE(cluster_->PlaceOperation(Op("op4", "h3")).queue_full);
  EXPECT_FALSE(cluster_->LoadOperation("op4"));
  EXPECT_FALSE(cluster_->QueueHasRoomFor(1));
  // A join needs no room.
  EXPECT_TRUE(cluster_->PlaceOperation(Op("op5", "h2")).joined);
  const auto stored = cluster_->LoadOperation("op2");
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->computation_id, "op1");
  EXPECT_EQ(cluster_->ListOperationIds(0, 10), (std::vector<std::string>{"op1", "op2", "op3", "op5"}));
}

TEST_F(RedisClusterTest, OnlyTheLastCancelStopsTheComputation) {
  cluster_->PlaceOperation(Op("a", "h"));
  cluster_->PlaceOperation(Op("b", "h"));
  const auto one = cluster_->CancelOperation("a", "a", Cancelled(), Cancelled());
  EXPECT_TRUE(one.cancelled);
  EXPECT_FALSE(one.computation_stopped);
  EXPECT_FALSE(cluster_->LoadComputation("a")->done);
  EXPECT_FALSE(cluster_->CancelOperation("a", "a", Cancelled(), Cancelled()).cancelled);  // already
  const auto last = cluster_->CancelOperation("b", "a", Cancelled(), Cancelled());
  EXPECT_TRUE(last.computation_stopped);
  const auto c = cluster_->LoadComputation("a");
  ASSERT_TRUE(c);
  EXPECT_TRUE(c->done);  // it was queued: it ends at once
  EXPECT_TRUE(c->cancelled);
  EXPECT_EQ(OperationSnapshotFromJson(c->state).state, OperationState::kCancelled);
  // A new identical request starts a new computation (the cancelled one is not joined).
  EXPECT_FALSE(cluster_->PlaceOperation(Op("c", "h")).joined);
}

TEST_F(RedisClusterTest, AJobWhoseLeaseRunsOutIsTakenOverAndOnlyTheFirstEndCounts) {
  cluster_->PlaceOperation(Op("j", "h"));
  // A 2 s lease: long enough that no stall of this test or of redis-server between the
  // renewal and worker-2's try lets it lapse early.
  const auto taken = cluster_->NextJob("worker-1", 2s, 100ms);
  ASSERT_TRUE(taken);
  EXPECT_EQ(taken->computation_id, "j");
  EXPECT_FALSE(taken->reclaimed);
  // Within the lease (renewed) nobody else gets it.
  cluster_->KeepLeases("worker-1", {taken->entry_id});
  EXPECT_FALSE(cluster_->NextJob("worker-2", 2s, 100ms));
  // worker-1 goes silent: past the lease worker-2 takes it over.
  std::this_thread::sleep_for(2500ms);
  const auto again = cluster_->NextJob("worker-2", 2s, 100ms);
  ASSERT_TRUE(again);
  EXPECT_TRUE(again->reclaimed);
  EXPECT_EQ(again->entry_id, taken->entry_id);
  OperationSnapshot done;
  done.state = OperationState::kSucceeded;
  done.result_status = Status::kOk;
  EXPECT_EQ(cluster_->FinishComputation("j", OperationSnapshotToJson(done), "worker-2", again->entry_id),
            RedisCluster::Finish::kRecorded);
  // The first worker, not dead after all, ends too: a duplicate, not recorded.
  EXPECT_EQ(cluster_->FinishComputation("j", OperationSnapshotToJson(done), "worker-1", taken->entry_id),
            RedisCluster::Finish::kDuplicate);
  EXPECT_TRUE(cluster_->LoadComputation("j")->done);
  EXPECT_EQ(cluster_->QueueLength(), 0u);  // acknowledged and deleted
  EXPECT_FALSE(cluster_->NextJob("worker-3", 300ms, 100ms));
}

TEST_F(RedisClusterTest, ACancelWhileQueuedFreesTheQueueAndLeavesNothingToRecord) {
  cluster_->PlaceOperation(Op("q1", "h1"));
  cluster_->PlaceOperation(Op("q2", "h2"));
  EXPECT_FALSE(cluster_->QueueHasRoomFor(1));
  EXPECT_TRUE(cluster_->CancelOperation("q1", "q1", Cancelled(), Cancelled()).computation_stopped);
  EXPECT_EQ(cluster_->QueueLength(), 1u);  // its entry left the queue with it
  EXPECT_TRUE(cluster_->QueueHasRoomFor(1));
  const auto job = cluster_->NextJob("worker-1", 10s, 100ms);
  ASSERT_TRUE(job);
  EXPECT_EQ(job->computation_id, "q2");
  // A cancel of a computation that no longer exists changes nothing and creates nothing.
  EXPECT_FALSE(cluster_->CancelOperation("ghost-op", "ghost", Cancelled(), Cancelled()).cancelled);
  EXPECT_FALSE(cluster_->LoadComputation("ghost"));
}

TEST_F(RedisClusterTest, ListingSkipsAndForgetsExpiredOperations) {
  for (int i = 0; i < 2; ++i) cluster_->PlaceOperation(Op("l" + std::to_string(i), "same"));  // joins: no queue room needed
  for (int i = 2; i < 6; ++i) cluster_->PlaceOperation(Op("l" + std::to_string(i), "same"));
  RedisConnection direct(ParseRedisUrl(redis_.Url()).value(), 2000ms);
  direct.Command({"DEL", "pkb:op:l0", "pkb:op:l1", "pkb:op:l3"});  // as if their TTL ended
  EXPECT_EQ(cluster_->ListOperationIds(0, 2), (std::vector<std::string>{"l2", "l4"}));
  EXPECT_EQ(cluster_->ListOperationIds(0, 10), (std::vector<std::string>{"l2", "l4", "l5"}));
  EXPECT_EQ(direct.Command({"ZCARD", "pkb:ops"}).integer, 3);  // the expired ids are gone from the index
}

TEST_F(RedisClusterTest, EveryDeadWorkersJobIsFoundHoweverManyArePending) {
  auto address = ParseRedisUrl(redis_.Url());
  RedisCluster::Options options;
  options.queue_capacity = 100;
  RedisCluster big(address.value(), options);
  std::vector<std::string> entries;
  for (int i = 0; i < 14; ++i) {
    auto n = Op("m" + std::to_string(i), "hash" + std::to_string(i));
    big.PlaceOperation(n);
    // Taken with a long lease, so that none of them is reclaimed while the 14 are placed.
    const auto job = big.NextJob(i < 12 ? "alive" : "dead", 60s, 100ms);
    ASSERT_TRUE(job);
    entries.push_back(job->entry_id);
  }
  // "alive" renews its 12 leases; "dead" holds the two newest and is silent.
  const std::vector<std::string> alive(entries.begin(), entries.begin() + 12);
  std::set<std::string> reclaimed;
  // The rescuer's lease (2 s) is 40 renewal periods of "alive": only a silent worker's
  // entries go idle that long.
  for (const auto until = std::chrono::steady_clock::now() + 20s;
       reclaimed.size() < 2 && std::chrono::steady_clock::now() < until;) {
    big.KeepLeases("alive", alive);
    if (auto job = big.NextJob("rescuer", 2s, 10ms); job && job->reclaimed) reclaimed.insert(job->computation_id);
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_EQ(reclaimed, (std::set<std::string>{"m12", "m13"}));
}

TEST_F(RedisClusterTest, ResultsAreStoredByHashAndAnUnreachableRedisIsATypedError) {
  cluster_->PutResult("abc", {"{\"x\":1}", "ok", ""});
  const auto r = cluster_->GetResult("abc");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->body, "{\"x\":1}");
  EXPECT_EQ(r->status, "ok");
  EXPECT_FALSE(cluster_->GetResult("nope"));
  EXPECT_TRUE(cluster_->Healthy());
  redis_.Stop();
  try {
    cluster_->GetResult("abc");
    ADD_FAILURE() << "no error with Redis stopped";
  } catch (const RedisError& e) {
    EXPECT_EQ(e.kind(), RedisError::Kind::kUnreachable);
  }
  EXPECT_FALSE(cluster_->Healthy());
  EXPECT_FALSE(cluster_->Ping());
  ASSERT_TRUE(redis_.Start());  // the AOF kept it
  EXPECT_TRUE(cluster_->Ping());
  EXPECT_TRUE(cluster_->Healthy());
  EXPECT_TRUE(cluster_->GetResult("abc"));
}

}  // namespace
}  // namespace pkbarrier::server::store
