// event_hub.hpp: hands the dashboard's live updates to its open Server-Sent-Events connections.
//
// The DDS loop publishes each update once; every subscribed client has its own bounded queue of
// shared, immutable event texts. publish() never waits for a client: it takes one mutex for a few
// pointer pushes. A client whose queue is full (a browser that stopped reading, a vanished peer whose
// socket has not timed out yet) is closed and forgotten; its EventSource reconnects and starts again
// from a fresh snapshot. Memory is bounded by max_clients x queue_depth pointers plus the distinct
// events still queued (at most queue_depth of them). The connection threads wait in next(). No I/O.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace phm::dashboard {

// One Server-Sent Event: "event: NAME\ndata: ...\n\n" (data must not contain a line feed; JSON dumps
// do not).
std::string format_sse(const std::string& event, const std::string& data);

class EventHub {
 public:
  using Event = std::shared_ptr<const std::string>;
  struct Options {
    std::size_t max_clients = 128;
    std::size_t queue_depth = 256;
  };
  struct Stats {
    std::size_t clients = 0;
    uint64_t dropped = 0;  // closed because their queue was full
    uint64_t refused = 0;  // refused at max_clients
    uint64_t published = 0;
  };
  class Client;

  explicit EventHub(Options options);
  ~EventHub();

  // Registers a client whose queue starts with `first` (its snapshot); nullptr when max_clients are
  // connected or the hub is closed.
  std::shared_ptr<Client> subscribe(Event first);
  void unsubscribe(const std::shared_ptr<Client>& client);
  // Queues `event` to every client; never waits for one.
  void publish(Event event);
  // Waits up to `timeout` for the client's events: the queued ones (possibly none at the timeout),
  // or nullopt once the client was closed (overflow, or the hub closed).
  std::optional<std::vector<Event>> next(const std::shared_ptr<Client>& client, std::chrono::milliseconds timeout);
  // Closes every client and refuses new ones (shutdown).
  void close();
  Stats stats() const;

 private:
  Options options_;
  mutable std::mutex mutex_;
  std::vector<std::shared_ptr<Client>> clients_;
  bool closed_ = false;
  Stats stats_;
};

class EventHub::Client {
 private:
  friend class EventHub;
  std::deque<Event> queue;
  bool closed = false;
  std::condition_variable cv;
};

}  // namespace phm::dashboard
