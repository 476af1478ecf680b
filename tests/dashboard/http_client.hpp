// http_client.hpp: a small HTTP/1.1 client over POSIX sockets for the dashboard's tests. It sends
// exactly the bytes a test gives (so malformed requests can be sent as they are), reads a response
// (Content-Length or chunked), and reads a Server-Sent-Events stream event by event. Header-only,
// blocking, with deadlines; loopback only.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>

namespace phm::testing::http {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

struct Response {
  int status = 0;
  std::map<std::string, std::string> headers;  // lower-case names
  std::string body;
};

class Connection {
 public:
  explicit Connection(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd_ < 0) throw std::runtime_error("socket");
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      ::close(fd_);
      fd_ = -1;
      throw std::runtime_error("connect to 127.0.0.1:" + std::to_string(port) + ": " + std::strerror(errno));
    }
  }
  ~Connection() { close(); }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  Connection(Connection&& o) noexcept : fd_(o.fd_), buf_(std::move(o.buf_)) { o.fd_ = -1; }

  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  // Closes with a reset (SO_LINGER 0): a client that vanishes mid-stream.
  void reset() {
    if (fd_ < 0) return;
    linger l{1, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_LINGER, &l, sizeof l);
    close();
  }
  int fd() const { return fd_; }

  // Sends all bytes; false when the peer closed first.
  bool send_all(const std::string& bytes) {
    std::size_t off = 0;
    while (off < bytes.size()) {
      const ssize_t n = ::send(fd_, bytes.data() + off, bytes.size() - off, MSG_NOSIGNAL);
      if (n <= 0) return false;
      off += static_cast<std::size_t>(n);
    }
    return true;
  }

  // Reads more bytes into the buffer; false on close, error or deadline.
  bool fill(Clock::time_point deadline) {
    const auto now = Clock::now();
    if (now >= deadline) return false;
    pollfd p{fd_, POLLIN, 0};
    const int ms = static_cast<int>(std::chrono::duration_cast<milliseconds>(deadline - now).count()) + 1;
    if (::poll(&p, 1, ms) <= 0) return false;
    char tmp[16384];
    const ssize_t n = ::recv(fd_, tmp, sizeof tmp, 0);
    if (n <= 0) return false;
    buf_.append(tmp, static_cast<std::size_t>(n));
    return true;
  }

  // Reads the status line and headers; nullopt on time-out or close before them.
  std::optional<Response> read_head(Clock::time_point deadline) {
    std::size_t end;
    while ((end = buf_.find("\r\n\r\n")) == std::string::npos) {
      if (!fill(deadline)) return std::nullopt;
    }
    Response r;
    const std::string head = buf_.substr(0, end);
    buf_.erase(0, end + 4);
    std::size_t line_end = head.find("\r\n");
    const std::string status_line = head.substr(0, line_end);
    if (status_line.size() < 12 || status_line.compare(0, 5, "HTTP/") != 0) return std::nullopt;
    r.status = std::stoi(status_line.substr(9, 3));
    while (line_end != std::string::npos) {
      const std::size_t next = head.find("\r\n", line_end + 2);
      const std::string line = head.substr(line_end + 2,
                                           next == std::string::npos ? std::string::npos : next - line_end - 2);
      const std::size_t colon = line.find(':');
      if (colon != std::string::npos) {
        std::string name = line.substr(0, colon);
        for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        std::string value = line.substr(colon + 1);
        while (!value.empty() && value.front() == ' ') value.erase(0, 1);
        r.headers[name] = value;
      }
      line_end = next;
    }
    return r;
  }

  // Reads one chunk of a chunked body into `out`; false at the last chunk, on close or time-out.
  bool read_chunk(std::string& out, Clock::time_point deadline) {
    std::size_t eol;
    while ((eol = buf_.find("\r\n")) == std::string::npos) {
      if (!fill(deadline)) return false;
    }
    const std::size_t size = std::stoul(buf_.substr(0, eol), nullptr, 16);
    while (buf_.size() < eol + 2 + size + 2) {
      if (!fill(deadline)) return false;
    }
    out.append(buf_, eol + 2, size);
    buf_.erase(0, eol + 2 + size + 2);
    return size > 0;
  }

  // A whole response: head and body (Content-Length, chunked, or until close).
  std::optional<Response> read_response(Clock::time_point deadline) {
    auto r = read_head(deadline);
    if (!r) return std::nullopt;
    if (auto it = r->headers.find("content-length"); it != r->headers.end()) {
      const std::size_t n = std::stoul(it->second);
      while (buf_.size() < n) {
        if (!fill(deadline)) return std::nullopt;
      }
      r->body = buf_.substr(0, n);
      buf_.erase(0, n);
    } else if (r->headers.count("transfer-encoding")) {
      while (read_chunk(r->body, deadline)) {
      }
    } else {
      while (fill(deadline)) {
      }
      r->body = std::move(buf_);
      buf_.clear();
    }
    return r;
  }

  std::string& buffer() { return buf_; }

 private:
  int fd_ = -1;
  std::string buf_;
};

// Sends `request` as it is on a new connection and reads the response; nullopt when the server closed
// without one or the deadline passed.
inline std::optional<Response> raw(int port, const std::string& request, milliseconds timeout = milliseconds(5000)) {
  Connection c(port);
  c.send_all(request);  // the server may answer (413, 431) and close before it has read everything
  return c.read_response(Clock::now() + timeout);
}

inline std::string request(const std::string& method, const std::string& target, const std::string& body = "",
                           const std::string& content_type = "application/json") {
  std::string r = method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n";
  if (!body.empty() || method == "POST" || method == "DELETE") {
    r += "Content-Type: " + content_type + "\r\nContent-Length: " + std::to_string(body.size()) + "\r\n";
  }
  return r + "\r\n" + body;
}

inline Response get(int port, const std::string& target, milliseconds timeout = milliseconds(5000)) {
  auto r = raw(port, request("GET", target), timeout);
  if (!r) throw std::runtime_error("GET " + target + ": no response");
  return *r;
}

inline Response post(int port, const std::string& target, const std::string& body,
                     milliseconds timeout = milliseconds(10000)) {
  auto r = raw(port, request("POST", target, body), timeout);
  if (!r) throw std::runtime_error("POST " + target + ": no response");
  return *r;
}

inline Response del(int port, const std::string& target, milliseconds timeout = milliseconds(10000)) {
  auto r = raw(port, request("DELETE", target), timeout);
  if (!r) throw std::runtime_error("DELETE " + target + ": no response");
  return *r;
}

struct Event {
  std::string name;  // "message" when the event had no name
  std::string data;
};

// A Server-Sent-Events stream (GET with Accept: text/event-stream), read event by event.
class EventStream {
 public:
  EventStream(int port, const std::string& target) : c_(port) {
    c_.send_all("GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nAccept: text/event-stream\r\n\r\n");
  }
  // The response head; the stream is open when it is 200 with text/event-stream.
  std::optional<Response> head(milliseconds timeout = milliseconds(5000)) {
    auto r = c_.read_head(Clock::now() + timeout);
    if (r) {
      chunked_ = r->headers.count("transfer-encoding") > 0;
      if (!chunked_) {
        text_ = std::move(c_.buffer());
        c_.buffer().clear();  // moved from: unspecified until cleared, and next() appends to it
      }
    }
    return r;
  }
  // The next event (comments skipped); nullopt on time-out or close.
  std::optional<Event> next(milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
      std::size_t end;
      while ((end = text_.find("\n\n")) != std::string::npos) {
        const std::string block = text_.substr(0, end);
        text_.erase(0, end + 2);
        Event e{"message", ""};
        bool any = false;
        std::size_t pos = 0;
        while (pos <= block.size()) {
          std::size_t nl = block.find('\n', pos);
          if (nl == std::string::npos) nl = block.size();
          const std::string line = block.substr(pos, nl - pos);
          if (line.rfind("event: ", 0) == 0)
            e.name = line.substr(7), any = true;
          else if (line.rfind("data: ", 0) == 0)
            e.data += line.substr(6), any = true;
          pos = nl + 1;
        }
        if (any && !e.data.empty()) return e;
      }
      if (chunked_) {
        if (!c_.read_chunk(text_, deadline)) return std::nullopt;
      } else {
        if (!c_.fill(deadline)) return std::nullopt;
        text_ += c_.buffer();
        c_.buffer().clear();
      }
    }
  }
  Connection& connection() { return c_; }

 private:
  Connection c_;
  bool chunked_ = false;
  std::string text_;
};

}  // namespace phm::testing::http
