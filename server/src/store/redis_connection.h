// A synchronous connection to Redis (hiredis), for the distributed store (issue 13,
// store/redis_cluster.h): the address of `--store redis://[USER:PASSWORD@]HOST:PORT[/DB]`,
// replies as plain values, and every failure as a typed RedisError that says what went
// wrong without the password.
//
// A connection that failed (Redis stopped, a timeout) is dropped and opened again by the
// next command, so one Redis restart costs the commands issued while it was down, not the
// connection's owner. Not thread-safe: one thread uses a connection at a time (the owner
// serialises; redis_cluster.h keeps one per blocking reader and one mutex-guarded one for
// the rest).
#ifndef PKBARRIER_SERVER_STORE_REDIS_CONNECTION_H_
#define PKBARRIER_SERVER_STORE_REDIS_CONNECTION_H_

#include <chrono>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "pkbarrier/api/expected.h"

struct redisContext;

namespace pkbarrier::server::store {

// Where Redis is, from `redis://[USER:PASSWORD@]HOST[:PORT][/DB]` (port 6379, database 0
// by default; a user without a password, `redis://:PASSWORD@…`, is the default user).
struct RedisAddress {
  std::string host;
  int port = 6379;
  int database = 0;
  std::string user;      // empty: AUTH with the password alone (the default user)
  std::string password;  // empty: no AUTH
  // The address with the password replaced by "***": for logs and messages.
  std::string Redacted() const;
};
// Parses a `redis://` URL; the error names the rule it breaks.
api::Expected<RedisAddress, std::string> ParseRedisUrl(const std::string& url);

class RedisError : public std::runtime_error {
 public:
  // kUnreachable: no connection (refused, timed out, closed); kAuth: Redis refused the
  // user or password (WRONGPASS, NOAUTH, NOPERM); kReply: Redis answered the command with an
  // error (a script error, OOM when full, a wrong type).
  enum class Kind { kUnreachable, kAuth, kReply };
  RedisError(Kind kind, const std::string& what) : std::runtime_error(what), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

// One reply, copied out of hiredis's (status replies are strings, RESP2).
struct RedisReply {
  enum class Type { kNil, kInteger, kString, kArray };
  Type type = Type::kNil;
  long long integer = 0;
  std::string str;
  std::vector<RedisReply> elements;

  bool nil() const { return type == Type::kNil; }
  // The string, or "" for nil; integers as their decimal text.
  std::string Text() const;
};

class RedisConnection {
 public:
  // `timeout`: connecting and each reply (a blocking command's own block time must be below it).
  RedisConnection(RedisAddress address, std::chrono::milliseconds timeout);
  ~RedisConnection();
  RedisConnection(const RedisConnection&) = delete;
  RedisConnection& operator=(const RedisConnection&) = delete;

  // Connects now when not connected (AUTH, SELECT). Throws RedisError.
  void Connect();
  // Runs one command. Throws RedisError; after a kUnreachable the connection is dropped
  // and the next call connects again.
  RedisReply Command(const std::vector<std::string>& args);
  // Several commands in one round trip (replies in order; an error reply of one of them
  // throws kReply after all were read).
  std::vector<RedisReply> Pipeline(const std::vector<std::vector<std::string>>& commands);

  // For a subscriber (redis_cluster.cc): sends a command without reading its reply, and
  // waits up to `wait` for the next pushed reply (nullopt on time out; the connection
  // stays usable). Throw RedisError as Command does.
  void Send(const std::vector<std::string>& args);
  std::optional<RedisReply> NextPushed(std::chrono::milliseconds wait);

  void Drop();
  bool connected() const { return context_ != nullptr; }
  const RedisAddress& address() const { return address_; }

 private:
  [[noreturn]] void FailUnreachable(const std::string& what);
  RedisReply TakeReply(void* raw);  // frees the hiredis reply; throws on an error reply

  RedisAddress address_;
  std::chrono::milliseconds timeout_;
  redisContext* context_ = nullptr;
};

}  // namespace pkbarrier::server::store

#endif  // PKBARRIER_SERVER_STORE_REDIS_CONNECTION_H_
