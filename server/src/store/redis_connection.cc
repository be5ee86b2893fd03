#include "store/redis_connection.h"

#include <poll.h>

#include <cctype>
#include <cerrno>
#include <cstring>

#include <hiredis/hiredis.h>

namespace pkbarrier::server::store {
namespace {

// %XX escapes in the user and password part of a URL (RFC 3986).
std::optional<std::string> PercentDecoded(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '%') {
      out += text[i];
      continue;
    }
    if (i + 2 >= text.size() || !std::isxdigit(static_cast<unsigned char>(text[i + 1])) ||
        !std::isxdigit(static_cast<unsigned char>(text[i + 2]))) {
      return std::nullopt;
    }
    out += static_cast<char>(std::stoi(text.substr(i + 1, 2), nullptr, 16));
    i += 2;
  }
  return out;
}

bool AllDigits(const std::string& s) {
  if (s.empty() || s.size() > 9) return false;
  for (char c : s) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

bool IsAuthFailure(const std::string& error) {
  return error.rfind("WRONGPASS", 0) == 0 || error.rfind("NOAUTH", 0) == 0 || error.rfind("NOPERM", 0) == 0 ||
         error.find("invalid password") != std::string::npos ||
         error.find("invalid username-password") != std::string::npos;
}

RedisReply Copy(const redisReply& r) {
  RedisReply out;
  switch (r.type) {
    case REDIS_REPLY_INTEGER:
      out.type = RedisReply::Type::kInteger;
      out.integer = r.integer;
      break;
    case REDIS_REPLY_STRING:
    case REDIS_REPLY_STATUS:
    case REDIS_REPLY_ERROR:
      out.type = RedisReply::Type::kString;
      out.str.assign(r.str, r.len);
      break;
    case REDIS_REPLY_ARRAY:
      out.type = RedisReply::Type::kArray;
      for (std::size_t i = 0; i < r.elements; ++i) out.elements.push_back(Copy(*r.element[i]));
      break;
    default: break;  // nil
  }
  return out;
}

}  // namespace

std::string RedisAddress::Redacted() const {
  std::string out = "redis://";
  if (!user.empty() || !password.empty()) out += user + (password.empty() ? "" : ":***") + "@";
  return out + host + ":" + std::to_string(port) + "/" + std::to_string(database);
}

api::Expected<RedisAddress, std::string> ParseRedisUrl(const std::string& url) {
  const std::string scheme = "redis://";
  if (url.rfind(scheme, 0) != 0) {
    return api::MakeUnexpected(std::string("--store: must be redis://[USER:PASSWORD@]HOST:PORT[/DB] (got a URL not "
                                           "starting with redis://)"));
  }
  std::string rest = url.substr(scheme.size());
  RedisAddress a;
  if (const auto at = rest.rfind('@'); at != std::string::npos) {
    const std::string credentials = rest.substr(0, at);
    rest = rest.substr(at + 1);
    const auto colon = credentials.find(':');
    auto user = PercentDecoded(credentials.substr(0, colon));
    auto password = PercentDecoded(colon == std::string::npos ? "" : credentials.substr(colon + 1));
    if (!user || !password) return api::MakeUnexpected(std::string("--store: a bad %XX escape in the credentials"));
    a.user = *user;
    a.password = *password;
    if (colon == std::string::npos) std::swap(a.user, a.password);  // redis://PASSWORD@host
  }
  if (const auto slash = rest.find('/'); slash != std::string::npos) {
    const std::string db = rest.substr(slash + 1);
    rest = rest.substr(0, slash);
    if (!db.empty()) {
      if (!AllDigits(db) || std::stoi(db) > 15) {
        return api::MakeUnexpected(std::string("--store: the database after '/' must be a number from 0 to 15"));
      }
      a.database = std::stoi(db);
    }
  }
  if (const auto colon = rest.rfind(':'); colon != std::string::npos) {
    const std::string port = rest.substr(colon + 1);
    rest = rest.substr(0, colon);
    if (!AllDigits(port) || std::stoi(port) < 1 || std::stoi(port) > 65535) {
      return api::MakeUnexpected(std::string("--store: the port must be a number from 1 to 65535"));
    }
    a.port = std::stoi(port);
  }
  if (rest.empty()) return api::MakeUnexpected(std::string("--store: the URL names no host"));
  a.host = rest;
  return a;
}

std::string RedisReply::Text() const { return type == Type::kInteger ? std::to_string(integer) : str; }

RedisConnection::RedisConnection(RedisAddress address, std::chrono::milliseconds timeout)
    : address_(std::move(address)), timeout_(timeout) {}

RedisConnection::~RedisConnection() { Drop(); }

void RedisConnection::Drop() {
  if (context_ != nullptr) redisFree(context_);
  context_ = nullptr;
}

void RedisConnection::FailUnreachable(const std::string& what) {
  Drop();
  throw RedisError(RedisError::Kind::kUnreachable, "Redis at " + address_.Redacted() + ": " + what);
}

RedisReply RedisConnection::TakeReply(void* raw) {
  if (raw == nullptr) {
    FailUnreachable(context_ != nullptr && context_->err != 0 ? context_->errstr : "no reply");
  }
  auto* reply = static_cast<redisReply*>(raw);
  const bool error = reply->type == REDIS_REPLY_ERROR;
  RedisReply out = Copy(*reply);
  freeReplyObject(reply);
  if (error) {
    throw RedisError(IsAuthFailure(out.str) ? RedisError::Kind::kAuth : RedisError::Kind::kReply,
                     "Redis at " + address_.Redacted() + " answered: " + out.str);
  }
  return out;
}

void RedisConnection::Connect() {
  if (context_ != nullptr) return;
  timeval tv{};
  tv.tv_sec = static_cast<long>(timeout_.count() / 1000);
  tv.tv_usec = static_cast<long>((timeout_.count() % 1000) * 1000);
  context_ = redisConnectWithTimeout(address_.host.c_str(), address_.port, tv);
  if (context_ == nullptr) FailUnreachable("cannot allocate a connection");
  if (context_->err != 0) FailUnreachable(std::string("cannot connect: ") + context_->errstr);
  redisSetTimeout(context_, tv);
  try {
    if (!address_.password.empty()) {
      if (address_.user.empty()) {
        Command({"AUTH", address_.password});
      } else {
        Command({"AUTH", address_.user, address_.password});
      }
    }
    if (address_.database != 0) Command({"SELECT", std::to_string(address_.database)});
    Command({"PING"});  // a server that wants a password says NOAUTH here
  } catch (const RedisError& e) {
    Drop();
    if (e.kind() == RedisError::Kind::kAuth) {
      throw RedisError(RedisError::Kind::kAuth, std::string(e.what()) +
                                                    " (authentication failed: check the user and password in "
                                                    "--store redis://USER:PASSWORD@HOST:PORT)");
    }
    throw;
  }
}

namespace {
struct Argv {
  explicit Argv(const std::vector<std::string>& args) {
    for (const std::string& a : args) {
      ptrs.push_back(a.data());
      lens.push_back(a.size());
    }
  }
  std::vector<const char*> ptrs;
  std::vector<std::size_t> lens;
};
}  // namespace

RedisReply RedisConnection::Command(const std::vector<std::string>& args) {
  Connect();
  Argv argv(args);
  void* raw = redisCommandArgv(context_, static_cast<int>(args.size()), argv.ptrs.data(), argv.lens.data());
  return TakeReply(raw);
}

std::vector<RedisReply> RedisConnection::Pipeline(const std::vector<std::vector<std::string>>& commands) {
  Connect();
  for (const auto& args : commands) {
    Argv argv(args);
    if (redisAppendCommandArgv(context_, static_cast<int>(args.size()), argv.ptrs.data(), argv.lens.data()) !=
        REDIS_OK) {
      FailUnreachable("cannot queue a command");
    }
  }
  std::vector<RedisReply> out;
  std::optional<RedisError> first_error;
  for (std::size_t i = 0; i < commands.size(); ++i) {
    void* raw = nullptr;
    if (redisGetReply(context_, &raw) != REDIS_OK) FailUnreachable(context_->errstr);
    try {
      out.push_back(TakeReply(raw));
    } catch (const RedisError& e) {
      if (e.kind() == RedisError::Kind::kUnreachable) throw;
      if (!first_error) first_error = e;
      out.emplace_back();
    }
  }
  if (first_error) throw *first_error;
  return out;
}

void RedisConnection::Send(const std::vector<std::string>& args) {
  Connect();
  Argv argv(args);
  if (redisAppendCommandArgv(context_, static_cast<int>(args.size()), argv.ptrs.data(), argv.lens.data()) !=
      REDIS_OK) {
    FailUnreachable("cannot queue a command");
  }
  int done = 0;
  while (!done) {
    if (redisBufferWrite(context_, &done) != REDIS_OK) FailUnreachable(context_->errstr);
  }
}

std::optional<RedisReply> RedisConnection::NextPushed(std::chrono::milliseconds wait) {
  Connect();
  void* raw = nullptr;
  if (redisGetReplyFromReader(context_, &raw) != REDIS_OK) FailUnreachable(context_->errstr);
  if (raw != nullptr) return TakeReply(raw);
  pollfd fd{context_->fd, POLLIN, 0};
  const int ready = ::poll(&fd, 1, static_cast<int>(wait.count()));
  if (ready < 0 && errno != EINTR) FailUnreachable(std::strerror(errno));
  if (ready <= 0) return std::nullopt;
  if (redisBufferRead(context_) != REDIS_OK) FailUnreachable(context_->errstr);
  if (redisGetReplyFromReader(context_, &raw) != REDIS_OK) FailUnreachable(context_->errstr);
  if (raw == nullptr) return std::nullopt;  // part of a reply: the rest comes with the next read
  return TakeReply(raw);
}

}  // namespace pkbarrier::server::store
