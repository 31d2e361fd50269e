// The web monitor's HTTP server: assets, the event stream, the overlay, commands.
#include "zenith/web/web_server.hpp"

#include <httplib.h>

#include <chrono>
#include <nlohmann/json.hpp>

#include "assets.hpp"
#include "zenith/io/error.hpp"

namespace zenith::web {

namespace {

using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kMaxEvents = 512;
constexpr auto kKeepAlive = std::chrono::seconds(10);

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void Error(httplib::Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content(Json{{"error", message}}.dump(), "application/json");
}

}  // namespace

bool WebServerOptions::IsValid(std::string* why) const {
  const auto fail = [why](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (bind_address.empty()) return fail("bind address must not be empty");
  if (port < 0 || port > 65535) return fail("port must be in [0, 65535]");
  if (!(update_rate_hz >= 1.0 && update_rate_hz <= 120.0))
    return fail("update_rate_hz must be in [1, 120]");
  if (max_pages < 1 || max_pages > 1000) return fail("max_pages must be in [1, 1000]");
  return true;
}

WebServer::WebServer(FleetView& view, WebServerOptions options, CommandHandler commands)
    : view_(view),
      options_(std::move(options)),
      commands_(std::move(commands)),
      server_(std::make_unique<httplib::Server>()) {
  std::string why;
  if (!options_.IsValid(&why)) throw InputError("web monitor: " + why);
}

WebServer::~WebServer() { Stop(); }

WebServer::Counters WebServer::counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counters_;
}

void WebServer::Tick() {
  std::vector<std::string> changes = view_.TakeChanges(NowNs());
  if (changes.empty()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::string& text : changes) {
      events_.push_back({next_seq_++, std::move(text)});
      if (events_.size() > kMaxEvents) events_.pop_front();
    }
  }
  changed_.notify_all();
}

void WebServer::Start() {
  httplib::Server& s = *server_;
  // Each open page holds a thread for its stream; the rest serve requests.
  const int threads = options_.max_pages + 8;
  s.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<size_t>(threads)); };
  // Without SO_REUSEPORT (httplib's default sets it): a second monitor on a port in use
  // must fail, not share the port with the first. SO_REUSEADDR only lets a restarted
  // monitor take its port back at once.
  s.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  s.set_exception_handler(
      [this](const httplib::Request&, httplib::Response& res, std::exception_ptr e) {
        std::string what = "unknown error";
        try {
          std::rethrow_exception(e);
        } catch (const std::exception& x) {
          what = x.what();
        } catch (...) {
        }
        {
          std::lock_guard<std::mutex> lock(mutex_);
          ++counters_.bad_requests;
        }
        Error(res, 500, what);
      });
  s.set_pre_routing_handler([this](const httplib::Request&, httplib::Response&) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++counters_.requests;
    return httplib::Server::HandlerResponse::Unhandled;
  });
  const auto serve_asset = [](const httplib::Request& req, httplib::Response& res) {
    const assets::Asset* a = assets::Find(req.path);
    if (!a) return Error(res, 404, "no such page: " + req.path);
    res.set_header("Cache-Control", "no-cache");
    res.set_content(std::string(a->body), std::string(a->content_type).c_str());
  };
  s.Get("/", serve_asset);
  s.Get(R"(/[a-z_]+\.(html|js|css|svg))", serve_asset);

  s.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(view_.SnapshotJson(NowNs()), "application/json");
  });
  s.Get("/api/health", [this](const httplib::Request&, httplib::Response& res) {
    const Counters c = counters();
    const FleetView::Counters v = view_.counters();
    res.set_content(Json{{"pages", c.pages_open},
                         {"robots", view_.robot_count()},
                         {"poses", v.poses},
                         {"images", v.images},
                         {"events", c.events},
                         {"commands_allowed", options_.allow_commands}}
                        .dump(),
                    "application/json");
  });
  s.Get("/api/image", [this](const httplib::Request& req, httplib::Response& res) {
    if (!req.has_param("ns")) return Error(res, 400, "expected ?ns=<robot namespace>");
    const std::string ns = req.get_param_value("ns");
    const auto jpeg = view_.ImageJpeg(ns);
    if (!jpeg)
      return Error(res, 404,
                   "no overlay from robot '" + ns +
                       "' yet (its localizer publishes one when debug_image_rate_hz > 0)");
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Image-Seq", std::to_string(jpeg->first));
    res.set_content(jpeg->second, "image/jpeg");
  });

  s.Post("/api/lifecycle", [this](const httplib::Request& req, httplib::Response& res) {
    const auto refuse = [&](int status, const std::string& why) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ++counters_.commands_refused;
      }
      Error(res, status, why);
    };
    if (!options_.allow_commands)
      return refuse(403, "commands are off: start the monitor with --allow-commands");
    if (req.get_header_value("Content-Type").rfind("application/json", 0) != 0)
      return refuse(415, "expected Content-Type: application/json");
    const Json body = Json::parse(req.body, nullptr, false);
    const auto text = [&](const char* key) -> std::string {
      if (!body.is_object() || !body.contains(key) || !body[key].is_string()) return "";
      return body[key].get<std::string>();
    };
    const std::string ns = text("ns"), component = text("component"),
                      transition = text("transition");
    if (component.empty() || transition.empty() || (body.contains("ns") && !body["ns"].is_string()))
      return refuse(400,
                    "expected a JSON object {\"ns\": NAMESPACE, \"component\": NAME, "
                    "\"transition\": configure|activate|deactivate|cleanup|shutdown}");
    CommandResult result;
    try {
      std::lock_guard<std::mutex> one_at_a_time(command_mutex_);
      result = commands_(ns, component, transition);
    } catch (const std::exception& e) {
      return refuse(504, e.what());
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++counters_.commands;
    }
    res.status = result.success ? 200 : 409;
    res.set_content(
        Json{{"success", result.success}, {"state", result.state}, {"message", result.message}}
            .dump(),
        "application/json");
  });

  s.Get("/events", [this](const httplib::Request&, httplib::Response& res) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (counters_.pages_open >= options_.max_pages) {
        ++counters_.pages_refused;
        return Error(res, 503,
                     "too many pages open (" + std::to_string(options_.max_pages) +
                         "; the monitor's max_pages)");
      }
      ++counters_.pages_open;
      ++counters_.pages_total;
    }
    struct Stream {
      bool started = false;
      std::uint64_t last_seq = 0;
      Clock::time_point last_write = Clock::now();
    };
    auto stream = std::make_shared<Stream>();
    res.set_header("Cache-Control", "no-store");
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, stream](std::size_t, httplib::DataSink& sink) {
          if (!sink.is_writable()) return false;
          std::string out;
          std::size_t sent = 0;
          const auto snapshot = [&] {
            {
              std::lock_guard<std::mutex> lock(mutex_);
              stream->last_seq = next_seq_ - 1;
            }
            out += "data: " + view_.SnapshotJson(NowNs()) + "\n\n";
            ++sent;
          };
          if (!stream->started) {
            stream->started = true;
            out = "retry: 1000\n\n";  // EventSource reconnects a second after a loss
            snapshot();
          } else {
            std::unique_lock<std::mutex> lock(mutex_);
            changed_.wait_for(lock, std::chrono::seconds(1),
                              [&] { return stopping_.load() || next_seq_ - 1 > stream->last_seq; });
            if (stopping_) {
              lock.unlock();
              sink.done();
              return true;
            }
            if (!events_.empty() && events_.front().seq > stream->last_seq + 1) {
              lock.unlock();  // fell behind the log: start again from a snapshot
              snapshot();
            } else {
              for (const Event& e : events_) {
                if (e.seq <= stream->last_seq) continue;
                out += "data: " + e.text + "\n\n";
                stream->last_seq = e.seq;
                ++sent;
              }
            }
          }
          if (out.empty()) {
            if (Clock::now() - stream->last_write < kKeepAlive) return true;
            out = ": keep-alive\n\n";
          }
          stream->last_write = Clock::now();
          if (sent > 0) {
            std::lock_guard<std::mutex> lock(mutex_);
            counters_.events += sent;
          }
          return sink.write(out.data(), out.size());
        },
        [this](bool) {
          std::lock_guard<std::mutex> lock(mutex_);
          --counters_.pages_open;
        });
  });

  port_ = options_.port == 0
              ? s.bind_to_any_port(options_.bind_address)
              : (s.bind_to_port(options_.bind_address, options_.port) ? options_.port : -1);
  if (port_ <= 0)
    throw InputError("web monitor: cannot listen on " + options_.bind_address + ":" +
                     std::to_string(options_.port) +
                     " (port in use, or not an address of this host?)");
  listener_ = std::thread([this] {
    server_->listen_after_bind();
    listener_done_ = true;
  });
  // httplib's stop() does nothing until the accept loop runs: a server stopped right
  // after Start() (a test, a container stopped at once) would never stop, and Stop()
  // would wait for it forever. Start() returns once the loop runs (or has ended).
  while (!server_->is_running() && !listener_done_)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ticker_ = std::thread([this] {
    const auto period = std::chrono::duration<double>(1.0 / options_.update_rate_hz);
    auto next = Clock::now();
    while (!stopping_) {
      Tick();
      next += std::chrono::duration_cast<Clock::duration>(period);
      const auto now = Clock::now();
      if (next < now) next = now;  // a late tick is not made up
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait_until(lock, next, [this] { return stopping_.load(); });
    }
  });
}

void WebServer::Stop() {
  if (stopping_.exchange(true)) return;
  changed_.notify_all();
  if (ticker_.joinable()) ticker_.join();
  server_->stop();
  if (listener_.joinable()) listener_.join();
}

}  // namespace zenith::web
