// The connections of `pkbarrier serve` between their requests: one epoll thread reads
// every connection that is not being answered, frames its next request (request_head.h)
// and hands a complete request to a pool of HTTP worker threads, which answer it
// (cpp-httplib's process_request, through a callback) and give the connection back.
//
// Why: cpp-httplib 0.11 serves a connection on one thread for its whole life, reading
// with a per-read timeout. Sixty-four clients that send a byte every few seconds then hold
// all 64 threads, and an idle keep-alive connection holds one until its timeout. Here a
// thread is held only while a complete request is answered:
//  - a request's head and body must arrive within `request_timeout` of its first byte
//    (a new connection's first byte within `request_timeout` of the accept): 408 and close
//    otherwise (a connection that sent nothing is closed without an answer);
//  - at most `max_connections` are open; beyond that the oldest idle keep-alive connection
//    is closed to make room, or, when none is idle, the new one is refused at once (503);
//  - an idle keep-alive connection waits here, on no thread, for `keep_alive`;
//  - pipelined requests are answered one after the other, in order;
//  - a connection closed after an answer is half-closed and drained for `linger` (so that
//    the client reads the answer rather than a reset), at most `max_lingering` at a time.
// What still holds a worker thread: a request being answered (long-polls and streams
// included, which routes/common.h caps), and a slow reader of a large response (each write
// may stall for `write_timeout`; the kernel's send buffer absorbs small responses).
//
// Ownership and threads: the reactor owns every Connection. One thread uses a connection
// at a time — the reactor's while it reads, parks or drains it, one worker's while it
// answers — handed over under the reactor's mutex. Adopt() may be called from any thread;
// Stop() from one controlling thread.
#ifndef PKBARRIER_SERVER_CONNECTION_REACTOR_H_
#define PKBARRIER_SERVER_CONNECTION_REACTOR_H_

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "request_head.h"

namespace httplib {
class ThreadPool;
}  // namespace httplib

namespace pkbarrier::server {

using ReactorClock = std::chrono::steady_clock;

// One client connection.
struct Connection {
  // kNone: not counted (new, or closed). kReading: a request is arriving. kIdle: a
  // keep-alive connection between requests. kBusy: a worker answers it. kLingering:
  // closing (half-closed after the last answer, input drained).
  enum class State { kNone, kReading, kIdle, kBusy, kLingering };
  int fd = -1;
  std::string remote_addr, local_addr;
  int remote_port = 0, local_port = 0;
  State state = State::kNone;
  bool watched = false;      // registered with epoll
  std::string in;            // bytes received and not yet answered
  std::size_t scanned = 0;   // of `in`: searched for an end of head, none found
  RequestFrame frame;        // the request at the front of `in`
  bool continue_sent = false;
  bool got_bytes = false;    // of the current request
  bool peer_closed = false;  // the client shut down its side: answer what is here, then close
  ReactorClock::time_point accepted, request_start, deadline;
  int served = 0;            // requests answered on it
};

// Why the reactor answers a request itself.
struct Refusal {
  enum class Reason { kHead, kRequestTimeout, kTooManyConnections };
  Reason reason = Reason::kHead;
  HeadError head_error = HeadError::kNone;  // kHead
  const RequestFrame* frame = nullptr;      // what was read of the request (may be empty)
  const Connection* connection = nullptr;
};

struct ReactorOptions {
  HeadLimits limits;
  std::size_t max_connections = 1024;
  std::size_t max_lingering = 256;
  std::size_t worker_threads = 64;
  int max_requests_per_connection = 1000;
  ReactorClock::duration request_timeout = std::chrono::seconds(10);
  ReactorClock::duration keep_alive = std::chrono::seconds(30);
  ReactorClock::duration linger = std::chrono::seconds(2);
  ReactorClock::duration write_timeout = std::chrono::seconds(10);
  // At Stop(), how long answers in progress may take before their sockets are shut down.
  ReactorClock::duration stop_grace = std::chrono::seconds(1);
};

// After an answer: keep the connection for the next request, close it (gracefully: the
// answer was sent), or abort it (it failed: a write error or timeout).
enum class AfterAnswer { kKeepOpen, kClose, kAbort };
// Answers the complete request at the front of `connection.in` (framed by
// connection.frame) on a worker thread; `close` asks for Connection: close.
using ServeRequest = std::function<AfterAnswer(Connection& connection, bool close)>;
// Renders the answer to a refusal (a complete HTTP/1.1 response with Connection: close);
// it also logs and counts it.
using RenderRefusal = std::function<std::string(const Refusal& refusal)>;

class ConnectionReactor {
 public:
  ConnectionReactor(ReactorOptions options, ServeRequest serve, RenderRefusal refuse);
  ~ConnectionReactor();
  ConnectionReactor(const ConnectionReactor&) = delete;
  ConnectionReactor& operator=(const ConnectionReactor&) = delete;

  // Takes an accepted socket (blocking or not; the reactor owns and closes it).
  void Adopt(int fd);
  // Closes every connection that is not being answered, lets answers in progress finish
  // for options.stop_grace (then shuts their sockets down), joins every thread.
  // Connections adopted later are closed at once. Idempotent.
  void Stop();

  // Whether Stop() has begun: an answer in progress is the connection's last.
  bool stopping() const { return stopping_.load(); }
  std::size_t max_connections() const { return options_.max_connections; }

  // Counts for the metrics (read at any time).
  std::size_t open() const { return open_.load(); }
  std::size_t idle() const { return idle_.load(); }
  std::size_t busy() const { return busy_.load(); }
  std::uint64_t accepted_total() const { return accepted_total_.load(); }
  std::uint64_t refused_total() const { return refused_total_.load(); }
  std::uint64_t timeouts_total() const { return timeouts_total_.load(); }
  std::uint64_t evicted_idle_total() const { return evicted_idle_total_.load(); }

 private:
  // What a worker does with a connection it gives back.
  enum class Handback { kNew, kPark, kClose, kLinger, kRefuse };
  struct Pending {
    Connection* connection;
    Handback what;
    int fd;  // kNew
  };

  void Loop();
  void Hand(Connection* c, Handback what, int fd = -1);
  void TakeHandbacks(ReactorClock::time_point now);
  void Register(int fd, ReactorClock::time_point now);
  void OnReadable(Connection* c, ReactorClock::time_point now);
  void Drain(Connection* c);
  // Frames the request at the front of c->in; true when it is complete with its body.
  // A refused head sets c->frame.status = kRefused.
  bool Frame(Connection* c);
  void Dispatch(Connection* c);
  void ServeOnWorker(Connection* c);
  void Refuse(Connection* c, const Refusal& refusal, ReactorClock::time_point now);
  void StartLinger(Connection* c, ReactorClock::time_point now);
  void Watch(Connection* c, bool on);
  void Park(Connection* c, ReactorClock::time_point now);
  void Close(Connection* c);
  void ExpireDeadlines(ReactorClock::time_point now);
  bool EvictOldestIdle();
  void SetState(Connection* c, Connection::State to);

  const ReactorOptions options_;
  const ServeRequest serve_;
  const RenderRefusal refuse_;
  int epoll_fd_ = -1;
  int wake_fd_ = -1;
  std::unique_ptr<httplib::ThreadPool> workers_;
  std::thread thread_;

  // The reactor thread's: every connection, by its own address.
  std::unordered_map<Connection*, std::unique_ptr<Connection>> connections_;
  std::size_t lingering_ = 0;

  std::mutex mu_;  // pending_, stopped_
  std::vector<Pending> pending_;
  bool stopped_ = false;  // the loop has ended: adopt nothing more

  std::atomic<bool> stopping_{false};
  std::atomic<std::size_t> open_{0}, idle_{0}, busy_{0};
  std::atomic<std::uint64_t> accepted_total_{0}, refused_total_{0}, timeouts_total_{0}, evicted_idle_total_{0};
  std::once_flag stop_once_;
};

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_CONNECTION_REACTOR_H_
