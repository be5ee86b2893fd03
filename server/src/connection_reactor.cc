#include "connection_reactor.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

// After the headers that include Eigen elsewhere; here only for httplib::ThreadPool.
#include <httplib.h>

namespace pkbarrier::server {
namespace {

constexpr std::size_t kReadChunk = 64 * 1024;
constexpr auto kScanInterval = std::chrono::milliseconds(20);
constexpr char kContinue[] = "HTTP/1.1 100 Continue\r\n\r\n";

void AddressOf(const sockaddr_storage& addr, std::string* ip, int* port) {
  char text[INET6_ADDRSTRLEN] = "";
  if (addr.ss_family == AF_INET) {
    const auto* a = reinterpret_cast<const sockaddr_in*>(&addr);
    ::inet_ntop(AF_INET, &a->sin_addr, text, sizeof text);
    *port = ntohs(a->sin_port);
  } else if (addr.ss_family == AF_INET6) {
    const auto* a = reinterpret_cast<const sockaddr_in6*>(&addr);
    ::inet_ntop(AF_INET6, &a->sin6_addr, text, sizeof text);
    *port = ntohs(a->sin6_port);
  }
  *ip = text;
}

void SendBestEffort(int fd, const std::string& bytes) {
  if (!bytes.empty()) (void)!::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
}

}  // namespace

ConnectionReactor::ConnectionReactor(ReactorOptions options, ServeRequest serve, RenderRefusal refuse)
    : options_(std::move(options)), serve_(std::move(serve)), refuse_(std::move(refuse)) {
  epoll_fd_ = ::epoll_create1(EPOLL_CLOEXEC);
  wake_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.ptr = nullptr;  // the wake-up
  ::epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, wake_fd_, &ev);
  workers_ = std::make_unique<httplib::ThreadPool>(std::max<std::size_t>(1, options_.worker_threads));
  thread_ = std::thread([this] { Loop(); });
}

ConnectionReactor::~ConnectionReactor() {
  Stop();
  ::close(wake_fd_);
  ::close(epoll_fd_);
}

void ConnectionReactor::Adopt(int fd) { Hand(nullptr, Handback::kNew, fd); }

void ConnectionReactor::Hand(Connection* c, Handback what, int fd) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopped_) {
      if (what == Handback::kNew) ::close(fd);
      return;
    }
    pending_.push_back({c, what, fd});
  }
  const std::uint64_t one = 1;
  (void)!::write(wake_fd_, &one, sizeof one);
}

void ConnectionReactor::Stop() {
  std::call_once(stop_once_, [this] {
    stopping_ = true;
    const std::uint64_t one = 1;
    (void)!::write(wake_fd_, &one, sizeof one);
    if (thread_.joinable()) thread_.join();
    workers_->shutdown();
  });
}

void ConnectionReactor::SetState(Connection* c, Connection::State to) {
  auto count = [this](Connection::State s) -> std::atomic<std::size_t>* {
    switch (s) {
      case Connection::State::kIdle: return &idle_;
      case Connection::State::kBusy: return &busy_;
      default: return nullptr;
    }
  };
  auto counted = [](Connection::State s) {
    return s == Connection::State::kReading || s == Connection::State::kIdle || s == Connection::State::kBusy;
  };
  const Connection::State from = c->state;
  if (auto* n = count(from)) --*n;
  if (auto* n = count(to)) ++*n;
  if (counted(from) && !counted(to)) --open_;
  if (!counted(from) && counted(to)) ++open_;
  if (from == Connection::State::kLingering) --lingering_;
  if (to == Connection::State::kLingering) ++lingering_;
  c->state = to;
}

void ConnectionReactor::Watch(Connection* c, bool on) {
  if (c->watched == on) return;
  epoll_event ev{};
  ev.events = EPOLLIN | EPOLLRDHUP;
  ev.data.ptr = c;
  ::epoll_ctl(epoll_fd_, on ? EPOLL_CTL_ADD : EPOLL_CTL_DEL, c->fd, &ev);
  c->watched = on;
}

void ConnectionReactor::Loop() {
  std::vector<epoll_event> events(256);
  ReactorClock::time_point next_scan = ReactorClock::now(), stop_deadline{};
  bool stop_began = false, sockets_shut = false;
  for (;;) {
    const int n = ::epoll_wait(epoll_fd_, events.data(), static_cast<int>(events.size()), 20);
    const ReactorClock::time_point now = ReactorClock::now();
    for (int i = 0; i < n; ++i) {
      auto* c = static_cast<Connection*>(events[static_cast<std::size_t>(i)].data.ptr);
      if (c == nullptr) {
        std::uint64_t ignored;
        (void)!::read(wake_fd_, &ignored, sizeof ignored);
      } else if (connections_.count(c) && c->watched) {
        OnReadable(c, now);
      }
    }
    TakeHandbacks(now);
    if (now >= next_scan) {
      next_scan = now + kScanInterval;
      ExpireDeadlines(now);
    }
    if (stopping_) {
      if (!stop_began) {
        stop_began = true;
        stop_deadline = now + options_.stop_grace;
      }
      // Everything that is not being answered closes now; an answer in progress is its
      // connection's last (ServeOnWorker), and after the grace its socket is shut down.
      std::vector<Connection*> done;
      for (auto& [c, owned] : connections_) {
        if (c->state != Connection::State::kBusy) done.push_back(c);
      }
      for (Connection* c : done) Close(c);
      if (connections_.empty()) break;
      if (!sockets_shut && now >= stop_deadline) {
        sockets_shut = true;
        for (auto& [c, owned] : connections_) ::shutdown(c->fd, SHUT_RDWR);
      }
    }
  }
  std::vector<Pending> left;
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopped_ = true;
    left.swap(pending_);
  }
  for (const Pending& p : left) {
    if (p.what == Handback::kNew) ::close(p.fd);
  }
}

void ConnectionReactor::TakeHandbacks(ReactorClock::time_point now) {
  std::vector<Pending> items;
  {
    std::lock_guard<std::mutex> lock(mu_);
    items.swap(pending_);
  }
  for (const Pending& p : items) {
    Connection* c = p.connection;
    switch (p.what) {
      case Handback::kNew: Register(p.fd, now); break;
      case Handback::kPark:
        if (stopping_) {
          Close(c);
        } else {
          Park(c, now);
        }
        break;
      case Handback::kClose: Close(c); break;
      case Handback::kLinger: StartLinger(c, now); break;
      case Handback::kRefuse: Refuse(c, {Refusal::Reason::kHead, c->frame.error, &c->frame, c}, now); break;
    }
  }
}

void ConnectionReactor::Register(int fd, ReactorClock::time_point now) {
  ++accepted_total_;
  if (stopping_) {
    ::close(fd);
    return;
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL, 0) | O_NONBLOCK);
  const int yes = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
  auto owned = std::make_unique<Connection>();
  Connection* c = owned.get();
  c->fd = fd;
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  if (::getpeername(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0) AddressOf(addr, &c->remote_addr, &c->remote_port);
  len = sizeof addr;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0) AddressOf(addr, &c->local_addr, &c->local_port);
  c->accepted = c->request_start = now;
  c->deadline = now + options_.request_timeout;
  connections_.emplace(c, std::move(owned));
  Watch(c, true);
  if (open_.load() >= options_.max_connections && !EvictOldestIdle()) {
    ++refused_total_;
    Refuse(c, {Refusal::Reason::kTooManyConnections, HeadError::kNone, &c->frame, c}, now);
    return;
  }
  SetState(c, Connection::State::kReading);
}

bool ConnectionReactor::EvictOldestIdle() {
  Connection* oldest = nullptr;
  for (auto& [c, owned] : connections_) {
    if (c->state == Connection::State::kIdle && (oldest == nullptr || c->deadline < oldest->deadline)) oldest = c;
  }
  if (oldest == nullptr) return false;
  ++evicted_idle_total_;
  Close(oldest);
  return true;
}

void ConnectionReactor::OnReadable(Connection* c, ReactorClock::time_point now) {
  if (c->state == Connection::State::kLingering) {
    Drain(c);
    return;
  }
  // Read what is there, up to one request at its largest and a chunk of the next.
  const std::size_t bound = options_.limits.max_head_bytes + options_.limits.max_body_bytes + kReadChunk;
  char buf[kReadChunk];
  while (c->in.size() < bound) {
    const ssize_t n = ::recv(c->fd, buf, sizeof buf, 0);
    if (n > 0) {
      if (c->state == Connection::State::kIdle) {
        SetState(c, Connection::State::kReading);
        c->request_start = now;
        c->deadline = now + options_.request_timeout;
      }
      c->got_bytes = true;
      c->in.append(buf, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      Close(c);  // reset
      return;
    }
    c->peer_closed = true;  // EOF: what is here may still be a complete request
    Watch(c, false);
    break;
  }
  if (Frame(c)) {
    Dispatch(c);
  } else if (c->frame.status == RequestFrame::Status::kRefused) {
    Refuse(c, {Refusal::Reason::kHead, c->frame.error, &c->frame, c}, now);
  } else if (c->peer_closed) {
    Close(c);  // an unfinished request is abandoned
  }
}

void ConnectionReactor::Drain(Connection* c) {
  char buf[kReadChunk];
  for (;;) {
    const ssize_t n = ::recv(c->fd, buf, sizeof buf, 0);
    if (n > 0) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
    if (n < 0 && errno == EINTR) continue;
    Close(c);  // EOF: the client has read the answer and closed
    return;
  }
}

bool ConnectionReactor::Frame(Connection* c) {
  if (c->frame.status != RequestFrame::Status::kComplete) {
    if (const std::size_t lead = LeadingEmptyLines(c->in); lead > 0) {
      c->in.erase(0, lead);
      c->scanned = 0;
    }
    if (c->in.empty()) return false;
    c->frame = FrameRequest(c->in, options_.limits, c->scanned);
    if (c->frame.status != RequestFrame::Status::kComplete) {
      c->scanned = c->in.size();
      return false;
    }
    if (c->frame.expects_continue) {
      // Answered here: httplib would write its own 100 Continue after the body.
      c->in.erase(c->frame.expect_begin, c->frame.expect_bytes);
      c->frame.head_bytes -= c->frame.expect_bytes;
      c->frame.expects_continue = false;
      if (!c->frame.body_unread && c->in.size() < c->frame.framed_bytes()) SendBestEffort(c->fd, kContinue);
    }
  }
  return c->in.size() >= c->frame.framed_bytes();
}

void ConnectionReactor::Dispatch(Connection* c) {
  Watch(c, false);
  SetState(c, Connection::State::kBusy);
  workers_->enqueue([this, c] { ServeOnWorker(c); });
}

void ConnectionReactor::ServeOnWorker(Connection* c) {
  for (;;) {
    const bool last = stopping_ || c->frame.close_after || c->served + 1 >= options_.max_requests_per_connection;
    const AfterAnswer after = serve_(*c, last);
    ++c->served;
    c->in.erase(0, std::min(c->in.size(), c->frame.framed_bytes()));
    c->scanned = 0;
    c->frame = RequestFrame{};
    c->got_bytes = !c->in.empty();
    if (after == AfterAnswer::kAbort) return Hand(c, Handback::kClose);
    if (after == AfterAnswer::kClose || last || stopping_) return Hand(c, Handback::kLinger);
    // A pipelined request that is already here is answered at once, in order.
    c->request_start = ReactorClock::now();
    if (Frame(c)) continue;
    if (c->frame.status == RequestFrame::Status::kRefused) return Hand(c, Handback::kRefuse);
    return Hand(c, c->peer_closed ? Handback::kClose : Handback::kPark);
  }
}

void ConnectionReactor::Park(Connection* c, ReactorClock::time_point now) {
  if (c->in.empty()) {
    SetState(c, Connection::State::kIdle);
    c->deadline = now + options_.keep_alive;
  } else {
    SetState(c, Connection::State::kReading);  // the start of the next request is here
    c->deadline = c->request_start + options_.request_timeout;
  }
  Watch(c, true);
}

void ConnectionReactor::Refuse(Connection* c, const Refusal& refusal, ReactorClock::time_point now) {
  SendBestEffort(c->fd, refuse_(refusal));
  StartLinger(c, now);
}

void ConnectionReactor::StartLinger(Connection* c, ReactorClock::time_point now) {
  if (stopping_ || lingering_ >= options_.max_lingering) {
    Close(c);
    return;
  }
  ::shutdown(c->fd, SHUT_WR);
  SetState(c, Connection::State::kLingering);
  c->in.clear();
  c->in.shrink_to_fit();
  c->deadline = now + options_.linger;
  Watch(c, true);
}

void ConnectionReactor::Close(Connection* c) {
  Watch(c, false);
  SetState(c, Connection::State::kNone);
  ::close(c->fd);
  connections_.erase(c);
}

void ConnectionReactor::ExpireDeadlines(ReactorClock::time_point now) {
  std::vector<Connection*> expired;
  for (auto& [c, owned] : connections_) {
    if (c->state != Connection::State::kBusy && c->state != Connection::State::kNone && now >= c->deadline) {
      expired.push_back(c);
    }
  }
  for (Connection* c : expired) {
    if (c->state == Connection::State::kReading && c->got_bytes) {
      ++timeouts_total_;
      Refuse(c, {Refusal::Reason::kRequestTimeout, HeadError::kNone, &c->frame, c}, now);
    } else {
      Close(c);  // idle, lingering, or a connection that never sent a byte
    }
  }
}

}  // namespace pkbarrier::server
