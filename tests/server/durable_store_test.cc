// The write-through of operations and results to the durable store and their recovery
// (server/src/store/operation_journal.h, durable_result_cache.h), without HTTP: what a
// restart reads back is what was written, and a store that cannot take a result loses
// nothing and says so. The whole process restart is tests/cli/durable_serve_test.cc.
#include <stdlib.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <spdlog/logger.h>
#include <spdlog/sinks/null_sink.h>
#include <spdlog/sinks/ostream_sink.h>

#include "operation.h"
#include "support/temp_dir.h"
#include "pkbarrier/api/analysis.h"
#include "pkbarrier/api/intermediate_codec.h"
#include "pkbarrier/api/validation.h"
#include "store/durable_result_cache.h"
#include "store/operation_journal.h"
#include "store/sqlite_store.h"

namespace pkbarrier::server::store {
namespace {

// A fresh directory with the store's file name in it.
class TempDir : public pkbarrier::testing::TempDir {
 public:
  TempDir() : pkbarrier::testing::TempDir("pkb_journal_") {}
  std::string File() const { return pkbarrier::testing::TempDir::File("pkbarrier.db"); }
};

std::shared_ptr<const api::ResolvedAnalysis> Endpoints(int count) {
  auto r = api::ParseAnalysisRequest(R"({"kind":"endpoints","game":{"pursuer":{"speed_ft_s":850},)"
                                     R"("evader":{"speed_ft_s":780}},"nu":{"min":-1,"max":0.4,"count":)" +
                                         std::to_string(count) + "}}",
                                     {});
  EXPECT_TRUE(r);
  return r.value();
}

std::shared_ptr<spdlog::logger> NullLogger() {
  return std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::null_sink_mt>());
}

TEST(OperationJournal, AnErrorSurvivesItsJsonRoundTrip) {
  api::OverBudget over;
  over.resource = api::Resource::kMemory;
  over.figure = 3.5e9;
  over.budget = 2e9;
  over.measured = true;
  over.fields = {"/grid", "/nu"};
  over.basis = "the grid";
  const OperationError error(OperationError::Reason::kOverBudget, 0.0, "req-1", over);
  const OperationError back = OperationErrorFromJson(OperationErrorToJson(error));
  EXPECT_EQ(back.reason, OperationError::Reason::kOverBudget);
  EXPECT_EQ(back.request_id, "req-1");
  ASSERT_TRUE(back.over_budget);
  EXPECT_EQ(back.over_budget->resource, api::Resource::kMemory);
  EXPECT_EQ(back.over_budget->figure, 3.5e9);
  EXPECT_EQ(back.over_budget->fields, over.fields);
  EXPECT_TRUE(back.over_budget->measured);
  const OperationError deadline(OperationError::Reason::kDeadline, 300.0, "");
  EXPECT_EQ(OperationErrorFromJson(OperationErrorToJson(deadline)).deadline_s, 300.0);
  // Text this build cannot read is still an error: internal.
  EXPECT_EQ(OperationErrorFromJson("not json").reason, OperationError::Reason::kInternal);
}

// Done operations come back as they ended; the queued ones of one computation come back on
// one fresh computation, queued; one its client cancelled stays cancelled.
TEST(OperationJournal, RecoverRebuildsWhatWasWritten) {
  TempDir dir;
  WallClock::time_point done_created;
  {
    SqliteStore store(dir.File());
    OperationJournal journal(store);
    auto finished = std::make_shared<Computation>("c1", Endpoints(5), "r1");
    ASSERT_TRUE(finished->TryAttach());
    Operation op1("o1", 1, finished, "r1");
    done_created = op1.Snapshot().create_time;
    journal.Accepted(op1);
    finished->MarkRunning(Clock::now() + std::chrono::hours(1));
    journal.ComputationChanged(*finished);
    finished->Succeed(Status::kNoSolution);
    journal.ComputationChanged(*finished);

    auto shared = std::make_shared<Computation>("c2", Endpoints(6), "r2");
    ASSERT_TRUE(shared->TryAttach());
    ASSERT_TRUE(shared->TryAttach());
    Operation op2("o2", 2, shared, "r2"), op3("o3", 3, shared, "r3");
    journal.Accepted(op2);
    journal.Accepted(op3);
    ASSERT_TRUE(op3.Cancel().cancelled);
    journal.OperationChanged(op3);
    shared->MarkRunning(Clock::now() + std::chrono::hours(1));
    journal.ComputationChanged(*shared);  // running when the process died
  }
  SqliteStore reopened(dir.File());
  OperationJournal journal(reopened);
  const OperationJournal::Recovery r = journal.Recover();
  EXPECT_EQ(r.max_sequence, 3u);
  EXPECT_TRUE(r.dropped.empty());
  ASSERT_EQ(r.operations.size(), 3u);
  const OperationSnapshot s1 = r.operations[0]->Snapshot();
  EXPECT_EQ(r.operations[0]->id(), "o1");
  EXPECT_EQ(s1.state, OperationState::kSucceeded);
  EXPECT_EQ(s1.result_status, Status::kNoSolution);
  EXPECT_EQ(std::chrono::duration_cast<std::chrono::milliseconds>(s1.create_time - done_created).count(), 0);
  EXPECT_TRUE(r.operations[0]->done_at());
  EXPECT_EQ(r.operations[0]->result_hash(), Endpoints(5)->hash());
  EXPECT_EQ(r.operations[1]->Snapshot().state, OperationState::kQueued);  // queued again
  EXPECT_EQ(r.operations[2]->Snapshot().state, OperationState::kCancelled);
  ASSERT_EQ(r.to_queue.size(), 1u);
  EXPECT_EQ(r.to_queue[0]->id(), "c2");
  EXPECT_EQ(r.to_queue[0], r.operations[1]->computation());
  EXPECT_EQ(r.to_queue[0]->wanted(), 1);
}

// The submitting token's owner id (access_tokens.h) is a column of the operation's row
// (schema step 2): written when accepted, restored with the operation.
// Writes the queued operation `id` (numbered `sequence`, submitted by `owner`) on a
// computation of its own.
void AcceptOperation(OperationJournal& journal, const std::string& id, int sequence, const std::string& owner) {
  auto computation = std::make_shared<Computation>("c" + id, Endpoints(10 + sequence), "r");
  ASSERT_TRUE(computation->TryAttach());
  journal.Accepted(Operation(id, static_cast<std::uint64_t>(sequence), computation, "r", owner));
}

TEST(OperationJournal, TheOwnerIsWrittenAndRestored) {
  TempDir dir;
  {
    SqliteStore store(dir.File());
    OperationJournal journal(store);
    AcceptOperation(journal, "o1", 1, "0123456789ab");
    AcceptOperation(journal, "o2", 2, "");
    ASSERT_TRUE(store.GetOperation("o1"));
    EXPECT_EQ(store.GetOperation("o1")->owner, "0123456789ab");
  }
  SqliteStore reopened(dir.File());
  const OperationJournal::Recovery r = OperationJournal(reopened).Recover();
  ASSERT_EQ(r.operations.size(), 2u);
  EXPECT_EQ(r.operations[0]->owner(), "0123456789ab");
  EXPECT_EQ(r.operations[1]->owner(), "");
}

// A database of schema version 1 (before owners) is migrated: its operations have no owner.
TEST(SqliteStoreMigration, VersionOneOperationsGetAnEmptyOwner) {
  TempDir dir;
  {
    SqliteStore store(dir.File());
    OperationJournal journal(store);
    AcceptOperation(journal, "o1", 1, "0123456789ab");
  }
  {
    SqliteDatabase v1(dir.File());
    v1.Execute("ALTER TABLE operations DROP COLUMN owner");  // the table as version 1 made it
    v1.Execute("PRAGMA user_version=1");
  }
  SqliteStore migrated(dir.File());
  EXPECT_EQ(SqliteDatabase(dir.File()).SchemaVersion(), 2);
  const auto record = migrated.GetOperation("o1");
  ASSERT_TRUE(record);
  EXPECT_EQ(record->owner, "");
}

TEST(DurableResultCache, AResultOutlivesTheProcessAndItsFirstReadReleasesIt) {
  TempDir dir;
  auto logger = NullLogger();
  const std::string hash = Endpoints(5)->hash();
  {
    SqliteStore store(dir.File());
    DurableResultCache cache(1000, store, *logger);
    auto result = std::make_shared<CachedResult>();
    result->body = std::string(3000, 'b');  // larger than the memory tier: only the store has it
    result->status = Status::kOutOfDomain;
    result->message = "why";
    cache.PutHeld(hash, result, std::chrono::steady_clock::now() + std::chrono::hours(1));
    EXPECT_EQ(cache.HeldBytes(), 3000u);
    EXPECT_FALSE(cache.CannotStore());
  }
  SqliteStore store(dir.File());
  DurableResultCache cache(1000, store, *logger);
  EXPECT_EQ(cache.HeldBytes(), 3000u);
  const auto peeked = cache.Peek(hash);
  ASSERT_TRUE(peeked);
  EXPECT_EQ(cache.HeldBytes(), 3000u) << "a look is not a read";
  const auto read = cache.Read(hash);
  ASSERT_TRUE(read);
  EXPECT_EQ(read->body, std::string(3000, 'b'));
  EXPECT_EQ(read->status, Status::kOutOfDomain);
  EXPECT_EQ(read->message, "why");
  EXPECT_EQ(cache.HeldBytes(), 0u);
  EXPECT_EQ(store.HeldResultBytes(), 0u);
  EXPECT_FALSE(cache.Get("0000"));
  EXPECT_EQ(cache.Misses(), 1u);
}

TEST(DurableResultCache, AResultTheStoreCannotTakeStaysInMemoryAndTheCacheSaysSo) {
  TempDir dir;
  auto logger = NullLogger();
  SqliteStore::Options options;
  options.max_bytes = 100;  // held results alone may not pass it
  SqliteStore store(dir.File(), options);
  DurableResultCache cache(1 << 20, store, *logger);
  EXPECT_EQ(cache.HeldLimitBytes(), 100u);
  auto result = std::make_shared<CachedResult>();
  result->body = std::string(500, 'x');
  cache.PutHeld("h", result, std::chrono::steady_clock::now() + std::chrono::hours(1));
  EXPECT_TRUE(cache.CannotStore());
  EXPECT_EQ(store.ResultBytes(), 0u);
  const auto kept = cache.Peek("h");
  ASSERT_TRUE(kept) << "not durable, but not lost";
  EXPECT_EQ(cache.HeldBytes(), 500u);
  // A result the store can take clears it.
  auto small = std::make_shared<CachedResult>();
  small->body = "ok";
  cache.PutHeld("s", small, std::chrono::steady_clock::now() + std::chrono::hours(1));
  EXPECT_FALSE(cache.CannotStore());
}

// The intermediates behind a result outlive the process: a dispersal result put with its
// document is read back, after the store is opened again, as an object equal to the one
// put (its blob re-encodes to the same bytes), and counted as a hit; a slot it does not
// have is a miss.
TEST(DurableResultCache, IntermediatesAreStoredBesideTheResultAndReadBackAfterARestart) {
  TempDir dir;
  auto logger = NullLogger();
  auto analysis = api::ParseAnalysisRequest(
      R"({"kind":"dispersal","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780}}})", {});
  ASSERT_TRUE(analysis);
  const std::string hash = analysis.value()->hash();
  api::AnalysisIntermediates produced;
  const api::AnalysisResult computed = api::RunAnalysisWith(*analysis.value(), RunContext{}, {}, &produced);
  ASSERT_EQ(computed.status, Status::kOk);
  ASSERT_TRUE(produced.Has(api::IntermediateSlot::kDispersal));
  {
    SqliteStore store(dir.File());
    DurableResultCache cache(1 << 20, store, *logger);
    auto result = std::make_shared<CachedResult>();
    result->body = computed.document.dump();
    result->intermediates = produced;
    cache.PutHeld(hash, result, std::chrono::steady_clock::now() + std::chrono::hours(1));
    EXPECT_GT(store.IntermediateBytes(), 1000u);
  }
  SqliteStore store(dir.File());
  DurableResultCache cache(1 << 20, store, *logger);
  const api::AnalysisIntermediates read = cache.GetIntermediates(hash, api::IntermediateSlot::kDispersal);
  ASSERT_TRUE(read.Has(api::IntermediateSlot::kDispersal));
  EXPECT_EQ(api::EncodeIntermediates(read), api::EncodeIntermediates(produced));
  EXPECT_EQ(cache.Hits(), 1u);
  EXPECT_TRUE(cache.GetIntermediates(hash, api::IntermediateSlot::kValueFunction).Empty());
  EXPECT_EQ(cache.Misses(), 1u);
  // A reader's look-up (an export, GET /v1/results/{hash}/values.nc) finds the same in the
  // store without counting a hit or a miss.
  const api::AnalysisIntermediates read_back = cache.ReadIntermediates(hash, api::IntermediateSlot::kDispersal);
  ASSERT_TRUE(read_back.Has(api::IntermediateSlot::kDispersal));
  EXPECT_EQ(api::EncodeIntermediates(read_back), api::EncodeIntermediates(produced));
  EXPECT_TRUE(cache.ReadIntermediates(hash, api::IntermediateSlot::kValueFunction).Empty());
  EXPECT_EQ(cache.Hits(), 1u);
  EXPECT_EQ(cache.Misses(), 1u);
}

// A stored blob that does not decode (damaged on disk, or written by a bug) is never used:
// the look-up is a miss, the error is logged with the result's hash, and the blob is
// removed, so the dependency is computed again (and stored again) by the analysis.
TEST(DurableResultCache, AnIntermediateThatDoesNotDecodeIsLoggedRemovedAndAMiss) {
  TempDir dir;
  std::ostringstream log;
  auto logger = std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::ostream_sink_mt>(log));
  SqliteStore store(dir.File());
  DurableResultCache cache(1 << 20, store, *logger);
  api::AnalysisIntermediates small;
  small.end_points = std::make_shared<EndPointSet>();
  std::string blob = api::EncodeIntermediates(small);
  blob.back() = static_cast<char>(blob.back() ^ 0x20);
  ASSERT_TRUE(store.PutIntermediate("h1", blob, 0));
  EXPECT_TRUE(cache.GetIntermediates("h1", api::IntermediateSlot::kEndPoints).Empty());
  EXPECT_EQ(cache.Misses(), 1u);
  EXPECT_NE(log.str().find(R"("event":"intermediate_unreadable")"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find(R"("result_hash":"h1")"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("SHA-256"), std::string::npos) << log.str();
  EXPECT_FALSE(store.GetIntermediate("h1", 1).has_value());
  EXPECT_EQ(store.IntermediateBytes(), 0u);
}

}  // namespace
}  // namespace pkbarrier::server::store
