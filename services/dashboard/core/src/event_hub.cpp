// event_hub.cpp: see event_hub.hpp.
#include "phm/dashboard/event_hub.hpp"

#include <algorithm>

namespace phm::dashboard {

std::string format_sse(const std::string& event, const std::string& data) {
  std::string out;
  out.reserve(event.size() + data.size() + 16);
  out += "event: ";
  out += event;
  out += "\ndata: ";
  out += data;
  out += "\n\n";
  return out;
}

EventHub::EventHub(Options options) : options_(options) {}

EventHub::~EventHub() { close(); }

std::shared_ptr<EventHub::Client> EventHub::subscribe(Event first) {
  std::lock_guard lock(mutex_);
  if (closed_ || clients_.size() >= options_.max_clients) {
    ++stats_.refused;
    return nullptr;
  }
  auto c = std::make_shared<Client>();
  if (first) c->queue.push_back(std::move(first));
  clients_.push_back(c);
  return c;
}

void EventHub::unsubscribe(const std::shared_ptr<Client>& client) {
  std::lock_guard lock(mutex_);
  client->closed = true;
  client->queue.clear();
  clients_.erase(std::remove(clients_.begin(), clients_.end(), client), clients_.end());
}

void EventHub::publish(Event event) {
  std::lock_guard lock(mutex_);
  ++stats_.published;
  for (auto it = clients_.begin(); it != clients_.end();) {
    Client& c = **it;
    if (c.queue.size() >= options_.queue_depth) {
      // It stopped reading: close it rather than hold or grow.
      c.closed = true;
      c.queue.clear();
      c.cv.notify_all();
      ++stats_.dropped;
      it = clients_.erase(it);
      continue;
    }
    c.queue.push_back(event);
    c.cv.notify_all();
    ++it;
  }
}

std::optional<std::vector<EventHub::Event>> EventHub::next(const std::shared_ptr<Client>& client,
                                                           std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  client->cv.wait_for(lock, timeout, [&] { return client->closed || !client->queue.empty(); });
  if (client->closed) return std::nullopt;
  std::vector<Event> out(std::make_move_iterator(client->queue.begin()), std::make_move_iterator(client->queue.end()));
  client->queue.clear();
  return out;
}

void EventHub::close() {
  std::lock_guard lock(mutex_);
  closed_ = true;
  for (auto& c : clients_) {
    c->closed = true;
    c->queue.clear();
    c->cv.notify_all();
  }
  clients_.clear();
}

EventHub::Stats EventHub::stats() const {
  std::lock_guard lock(mutex_);
  Stats s = stats_;
  s.clients = clients_.size();
  return s;
}

}  // namespace phm::dashboard
