#include "request_stream.h"

#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace pkbarrier::server {
namespace {

thread_local ServedRequest* current = nullptr;

}  // namespace

RequestStream::RequestStream(const Connection& connection, ReactorClock::duration write_timeout)
    : connection_(connection),
      timeout_ms_(static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(write_timeout).count())),
      end_(std::min(connection.in.size(), connection.frame.framed_bytes())) {}

bool RequestStream::is_writable() const {
  // A half-closed client still reads (`printf ... | nc -N`): only a reset or hang-up ends writing.
  pollfd p{connection_.fd, POLLOUT, 0};
  return !failed_ && !(::poll(&p, 1, 0) > 0 && (p.revents & (POLLHUP | POLLERR)) != 0);
}

ssize_t RequestStream::read(char* ptr, size_t size) {
  const std::size_t n = std::min(size, end_ - read_);
  std::memcpy(ptr, connection_.in.data() + read_, n);
  read_ += n;
  return static_cast<ssize_t>(n);
}

ssize_t RequestStream::write(const char* ptr, size_t size) {
  std::size_t sent = 0;
  while (sent < size && !failed_) {
    const ssize_t n = ::send(connection_.fd, ptr + sent, size - sent, MSG_NOSIGNAL);
    if (n >= 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      failed_ = true;
      break;
    }
    pollfd p{connection_.fd, POLLOUT, 0};
    if (::poll(&p, 1, timeout_ms_) <= 0 || (p.revents & (POLLERR | POLLHUP))) failed_ = true;
  }
  written_ += sent;
  return failed_ ? -1 : static_cast<ssize_t>(size);
}

void RequestStream::get_remote_ip_and_port(std::string& ip, int& port) const {
  ip = connection_.remote_addr;
  port = connection_.remote_port;
}

void RequestStream::get_local_ip_and_port(std::string& ip, int& port) const {
  ip = connection_.local_addr;
  port = connection_.local_port;
}

bool PeerGone(int fd) {
  pollfd p{fd, POLLRDHUP, 0};
  return ::poll(&p, 1, 0) > 0 && (p.revents & (POLLRDHUP | POLLHUP | POLLERR)) != 0;
}

ServedRequest::ServedRequest(const Connection& connection, const RequestStream& stream)
    : connection_(connection), stream_(stream), previous_(current) {
  current = this;
}

ServedRequest::~ServedRequest() { current = previous_; }

ServedRequest* ServedRequest::Current() { return current; }

bool CurrentClientGone() { return current != nullptr && current->ClientGone(); }

}  // namespace pkbarrier::server
