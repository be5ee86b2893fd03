#include "support/raw_http.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <sstream>

namespace pkbarrier::testing {
namespace {

using Clock = std::chrono::steady_clock;

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

int Remaining(Clock::time_point until) {
  return static_cast<int>(std::max<long long>(
      0, std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count()));
}

// The response at the front of `bytes`: how many bytes it takes, 0 when it is not
// complete (a response without Content-Length is complete only when `at_eof`).
std::size_t ParseFirst(const std::string& bytes, bool at_eof, RawResponse* r) {
  const std::size_t end = bytes.find("\r\n\r\n");
  if (end == std::string::npos || bytes.compare(0, 5, "HTTP/") != 0) return 0;
  r->head = bytes.substr(0, end);
  r->status = std::atoi(r->head.c_str() + 9);
  const std::size_t body_at = end + 4;
  if (r->status == 100) return body_at;  // an interim answer: no body
  const std::string length = r->Header("Content-Length");
  if (length.empty()) {
    if (!at_eof) return 0;
    r->body = bytes.substr(body_at);
    return bytes.size();
  }
  const std::size_t n = std::strtoull(length.c_str(), nullptr, 10);
  if (bytes.size() < body_at + n) return 0;
  r->body = bytes.substr(body_at, n);
  return body_at + n;
}

}  // namespace

std::string RawResponse::Header(const std::string& name) const {
  const std::string key = "\r\n" + Lower(name) + ":";
  const std::string lower = Lower(head);
  const std::size_t at = lower.find(key);
  if (at == std::string::npos) return "";
  std::size_t b = at + key.size();
  const std::size_t e = head.find("\r\n", b);
  while (b < head.size() && head[b] == ' ') ++b;
  return head.substr(b, e == std::string::npos ? std::string::npos : e - b);
}

std::vector<RawResponse> ParseResponses(const std::string& bytes, std::string* rest) {
  std::vector<RawResponse> out;
  std::size_t at = 0;
  for (;;) {
    RawResponse r;
    const std::size_t used = ParseFirst(bytes.substr(at), true, &r);
    if (used == 0) break;
    at += used;
    out.push_back(std::move(r));
  }
  if (rest) *rest = bytes.substr(at);
  return out;
}

RawConnection::RawConnection(int port) {
  fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd_ < 0) return;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) Close();
}

RawConnection::RawConnection(RawConnection&& other) noexcept
    : fd_(other.fd_), buffer_(std::move(other.buffer_)), eof_(other.eof_) {
  other.fd_ = -1;
}

RawConnection::~RawConnection() { Close(); }

void RawConnection::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool RawConnection::Send(const std::string& bytes) {
  for (std::size_t sent = 0; fd_ >= 0 && sent < bytes.size();) {
    const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return fd_ >= 0;
}

std::size_t RawConnection::SendUntilAnswered(const std::string& bytes, std::chrono::milliseconds timeout) {
  const auto until = Clock::now() + timeout;
  std::size_t sent = 0;
  RawResponse parsed;
  while (fd_ >= 0 && !eof_ && sent < bytes.size() && ParseFirst(buffer_, false, &parsed) == 0) {
    const int left = Remaining(until);
    if (left == 0) break;
    pollfd p{fd_, POLLIN | POLLOUT, 0};
    if (::poll(&p, 1, std::min(left, 100)) <= 0) continue;
    if (p.revents & (POLLIN | POLLHUP | POLLERR)) {
      ReadSome(std::chrono::milliseconds(0));
      continue;
    }
    const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK)) continue;
    if (n <= 0) break;  // reset: what the server answered is read by ReadResponse
    sent += static_cast<std::size_t>(n);
  }
  return sent;
}

bool RawConnection::ReadSome(std::chrono::milliseconds timeout) {
  if (fd_ < 0 || eof_) return false;
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return true;
  char buf[65536];
  const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
  if (n <= 0) {
    eof_ = true;
    return false;
  }
  buffer_.append(buf, static_cast<std::size_t>(n));
  return true;
}

RawResponse RawConnection::ReadResponse(std::chrono::milliseconds timeout) {
  const auto until = Clock::now() + timeout;
  for (;;) {
    RawResponse r;
    if (const std::size_t used = ParseFirst(buffer_, eof_, &r); used > 0) {
      buffer_.erase(0, used);
      return r;
    }
    const int left = Remaining(until);
    if (left == 0 || eof_ || fd_ < 0) return {};
    ReadSome(std::chrono::milliseconds(std::min(left, 100)));
  }
}

std::string RawConnection::ReadUntilClosed(std::chrono::milliseconds timeout) {
  const auto until = Clock::now() + timeout;
  while (Remaining(until) > 0 && ReadSome(std::chrono::milliseconds(std::min(Remaining(until), 100)))) {
  }
  std::string out;
  out.swap(buffer_);
  return out;
}

bool RawConnection::WaitClosed(std::chrono::milliseconds timeout) {
  const auto until = Clock::now() + timeout;
  while (!eof_ && fd_ >= 0) {
    const int left = Remaining(until);
    if (left == 0) return false;
    ReadSome(std::chrono::milliseconds(std::min(left, 100)));
  }
  return true;
}

RawResponse HttpOnce(int port, const std::string& method, const std::string& target, const std::string& body,
                     const std::string& headers, std::chrono::milliseconds timeout) {
  RawConnection c(port);
  std::string request = method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n" + headers;
  if (!body.empty() || method == "POST") {
    request += "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) + "\r\n";
  }
  request += "\r\n" + body;
  if (!c.Send(request)) return {};
  const std::vector<RawResponse> got = ParseResponses(c.ReadUntilClosed(timeout));
  for (const RawResponse& r : got) {
    if (r.status != 100) return r;
  }
  return {};
}

double Metric(int port, const std::string& name) {
  std::istringstream lines(HttpOnce(port, "GET", "/metrics").body);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind(name + " ", 0) == 0) return std::stod(line.substr(name.size() + 1));
  }
  return -1;
}

}  // namespace pkbarrier::testing
