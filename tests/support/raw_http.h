// HTTP over plain sockets for the tests, for what a client library will not send
// (pipelined requests, slow heads, missing Host, odd methods) and for counting what the
// server answers. Every call has a timeout; nothing here throws.
#ifndef PKBARRIER_TESTS_SUPPORT_RAW_HTTP_H_
#define PKBARRIER_TESTS_SUPPORT_RAW_HTTP_H_

#include <chrono>
#include <string>
#include <vector>

namespace pkbarrier::testing {

struct RawResponse {
  int status = -1;  // −1: no (complete) response
  std::string head, body;
  // The value of header `name` (case-insensitive), empty when absent.
  std::string Header(const std::string& name) const;
};

// The complete responses at the front of `bytes` (bodies by Content-Length; a response
// without one extends to the end); `*rest` gets what follows them.
std::vector<RawResponse> ParseResponses(const std::string& bytes, std::string* rest = nullptr);

// A TCP connection to 127.0.0.1:port.
class RawConnection {
 public:
  explicit RawConnection(int port);
  ~RawConnection();
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;
  RawConnection(RawConnection&& other) noexcept;

  bool connected() const { return fd_ >= 0; }
  bool Send(const std::string& bytes);
  // Sends `bytes` while reading what the server answers, and stops sending as soon as a
  // complete response has arrived (kept for ReadResponse), the server closes, or `timeout`
  // passes: for a request the server refuses before it has read it all. Returns the
  // number of bytes sent.
  std::size_t SendUntilAnswered(const std::string& bytes, std::chrono::milliseconds timeout);
  // The next complete response (status −1 when none arrives within `timeout`, or the
  // connection closes first).
  RawResponse ReadResponse(std::chrono::milliseconds timeout);
  // Everything until the server closes the connection, or `timeout` passes.
  std::string ReadUntilClosed(std::chrono::milliseconds timeout);
  // Whether the server closes (or resets) the connection within `timeout`; what it sent
  // meanwhile is kept for ReadResponse.
  bool WaitClosed(std::chrono::milliseconds timeout);
  void Close();

 private:
  // Reads what arrives within `timeout` into buffer_; false on EOF or error.
  bool ReadSome(std::chrono::milliseconds timeout);
  int fd_ = -1;
  std::string buffer_;
  bool eof_ = false;
};

// One request on a new connection (with Connection: close), read to the end: `headers`
// are extra "Name: value\r\n" lines; a POST or a body gets Content-Type: application/json
// and Content-Length.
RawResponse HttpOnce(int port, const std::string& method, const std::string& target, const std::string& body = "",
                     const std::string& headers = "", std::chrono::milliseconds timeout = std::chrono::seconds(10));

// The value of the un-labelled metric `name` on `port`'s /metrics (−1: absent).
double Metric(int port, const std::string& name);

}  // namespace pkbarrier::testing

#endif  // PKBARRIER_TESTS_SUPPORT_RAW_HTTP_H_
