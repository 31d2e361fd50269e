// The web monitor's HTTP server (cpp-httplib): one page and its script from the binary
// (assets/), a Server-Sent Events stream of the FleetView's changes, the latest overlay of
// a robot as JPEG, and lifecycle commands only when allowed. Binds to loopback unless told
// otherwise.
//
//   GET  /                     the page (also /app.js, /style.css)
//   GET  /events               text/event-stream: a snapshot, then the changes, at most
//                              update_rate_hz; a comment every 10 s keeps proxies open
//   GET  /api/state            the snapshot as JSON
//   GET  /api/image?ns=NS      the latest debug overlay of robot NS (image/jpeg)
//   GET  /api/health           {"pages": n, ...}
//   POST /api/lifecycle        {"ns": NS, "component": NAME, "transition": T}; 403 unless
//                              allow_commands; only application/json (a form on another
//                              site cannot send it without a preflight we never answer)
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "zenith/web/fleet_view.hpp"

namespace httplib {
class Server;
}

namespace zenith::web {

struct WebServerOptions {
  std::string bind_address = "127.0.0.1";
  int port = 8080;  // 0: any free port (port() says which)
  bool allow_commands = false;
  double update_rate_hz = 30.0;
  int max_pages = 32;  // open event streams; more are answered 503

  bool IsValid(std::string* why) const;
};

struct CommandResult {
  bool success = false;
  std::string state, message;
};
// Runs a lifecycle transition of a component of a namespace; may block for seconds.
using CommandHandler = std::function<CommandResult(
    const std::string& ns, const std::string& component, const std::string& transition)>;

class WebServer {
 public:
  WebServer(FleetView& view, WebServerOptions options, CommandHandler commands);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  // Binds and serves on threads of its own; InputError naming the address when the port
  // cannot be bound.
  void Start();
  // Ends every stream and stops; idempotent.
  void Stop();
  int port() const { return port_; }

  struct Counters {
    int pages_open = 0;
    std::uint64_t pages_total = 0, pages_refused = 0, events = 0, requests = 0, bad_requests = 0,
                  commands = 0, commands_refused = 0;
  };
  Counters counters() const;

 private:
  void Tick();  // the changes of the view, into the event log
  struct Event {
    std::uint64_t seq;
    std::string text;
  };

  FleetView& view_;
  WebServerOptions options_;
  CommandHandler commands_;
  std::unique_ptr<httplib::Server> server_;
  int port_ = 0;
  std::thread listener_, ticker_;
  std::atomic<bool> stopping_{false};
  std::atomic<bool> listener_done_{false};  // its accept loop has returned
  // The event log every stream reads from, bounded: a stream that falls behind it starts
  // again from a snapshot.
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Event> events_;
  std::uint64_t next_seq_ = 1;
  Counters counters_;
  std::mutex command_mutex_;  // one lifecycle command at a time
};

}  // namespace zenith::web
