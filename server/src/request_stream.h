// What cpp-httplib and the routes see of one request that the connection reactor framed
// (connection_reactor.h):
//  - RequestStream, the httplib::Stream that httplib's process_request reads the request
//    from and writes the answer to. Reads serve the framed bytes and then end: the socket
//    is never read here, so a request without Content-Length has an empty body at once
//    (RFC 9112 §6.3) instead of a read until the timeout. Writes go to the socket, each
//    stall bounded by the write timeout, and are counted (the access log's size).
//  - ServedRequest, set on the worker thread for the time of one answer: when the request
//    started, what was written, whether the client has gone away (routes stop waiting
//    for it), and whether the answer closes the connection.
//
// Thread-safety: both belong to the worker thread that answers the request.
#ifndef PKBARRIER_SERVER_REQUEST_STREAM_H_
#define PKBARRIER_SERVER_REQUEST_STREAM_H_

#include <cstddef>
#include <string>

#include "connection_reactor.h"

// After the headers that include Eigen (<resolv.h>, via httplib.h, defines the macro _res).
#include <httplib.h>

namespace pkbarrier::server {

class RequestStream : public httplib::Stream {
 public:
  RequestStream(const Connection& connection, ReactorClock::duration write_timeout);

  bool is_readable() const override { return read_ < end_; }
  // False after a failed write, or once the connection is reset or hung up (httplib's
  // data sinks ask before each chunk). A half-closed client still reads: writable.
  bool is_writable() const override;
  ssize_t read(char* ptr, size_t size) override;
  ssize_t write(const char* ptr, size_t size) override;
  void get_remote_ip_and_port(std::string& ip, int& port) const override;
  void get_local_ip_and_port(std::string& ip, int& port) const override;
  socket_t socket() const override { return connection_.fd; }

  std::size_t bytes_written() const { return written_; }
  // A write failed or stalled past the timeout: the connection is unusable.
  bool failed() const { return failed_; }

 private:
  const Connection& connection_;
  const int timeout_ms_;
  std::size_t read_ = 0;
  const std::size_t end_;
  std::size_t written_ = 0;
  bool failed_ = false;
};

// Whether the peer of `fd` has closed, half-closed or reset the connection (no wait): a
// client that hung up while it waited for an answer.
bool PeerGone(int fd);

class ServedRequest {
 public:
  // Makes this the current request of the thread until destroyed.
  ServedRequest(const Connection& connection, const RequestStream& stream);
  ~ServedRequest();
  ServedRequest(const ServedRequest&) = delete;
  ServedRequest& operator=(const ServedRequest&) = delete;

  // The request answered on this thread; nullptr outside one (in-process callers).
  static ServedRequest* Current();

  // When the request's first byte arrived (or, pipelined, when its answer began).
  ReactorClock::time_point start() const { return connection_.request_start; }
  std::size_t response_bytes() const { return stream_.bytes_written(); }
  bool ClientGone() const { return PeerGone(connection_.fd); }
  // The answer says Connection: close.
  void CloseAfterAnswer() { close_after_answer_ = true; }
  bool close_after_answer() const { return close_after_answer_; }

 private:
  const Connection& connection_;
  const RequestStream& stream_;
  bool close_after_answer_ = false;
  ServedRequest* previous_;
};

// ServedRequest::Current()->ClientGone(), false outside a served request.
bool CurrentClientGone();

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_REQUEST_STREAM_H_
