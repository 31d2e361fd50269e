// WebMonitorComponent: the fleet in a browser. A shell around zenith/web: FleetSubscriptions
// feed a FleetView on the component's thread, a WebServer serves it (zenith monitor --web
// hosts this component too). Lifecycle buttons reach other containers through a
// LifecycleClient per namespace, only when allow_commands is set.
#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>

#include "zenith/io/error.hpp"
#include "zenith/runtime/component.hpp"
#include "zenith/runtime/lifecycle_client.hpp"
#include "zenith/runtime/worker.hpp"
#include "zenith/web/fleet_subscriptions.hpp"
#include "zenith/web/fleet_view.hpp"
#include "zenith/web/web_server.hpp"

namespace zenith::components {

class WebMonitorComponent final : public runtime::Component {
 public:
  explicit WebMonitorComponent(std::string name) : Component(std::move(name)) {
    auto& p = parameters();
    const web::WebServerOptions defaults;
    p.Declare({"bind_address", defaults.bind_address,
               "address to listen on: 127.0.0.1 (this host only) or 0.0.0.0 (every interface)"});
    p.Declare(
        {"port", std::int64_t{defaults.port}, "TCP port of the page (0: any free port)", 0, 65535});
    p.Declare({"allow_commands", false,
               "show lifecycle buttons and accept POST /api/lifecycle (off: the page only looks)"});
    p.Declare(
        {"update_rate_hz", defaults.update_rate_hz, "page updates per second at most", 1.0, 120.0});
    p.Declare({"max_pages", std::int64_t{defaults.max_pages},
               "open pages at most; more are answered 503", 1, 1000});
    p.Declare({"namespaces", std::string(""),
               "robots to show, comma-separated (empty: every robot discovery finds)"});
    p.Declare({"command_timeout_s", 10.0, "how long a lifecycle button waits for its answer", 0.5,
               120.0});
  }

  std::string Fault() const override { return worker_.error(); }
  runtime::StatusReport Status() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!server_) return runtime::StatusReport("not serving");
    const web::WebServer::Counters c = server_->counters();
    const web::FleetView::Counters v = view_->counters();
    runtime::StatusReport s("serving http://" + parameters().Get<std::string>("bind_address") +
                            ":" + std::to_string(server_->port()) + "/");
    s.Set("port", server_->port())
        .Set("pages_open", c.pages_open)
        .Set("pages_total", c.pages_total)
        .Set("pages_refused", c.pages_refused)
        .Set("events_sent", c.events)
        .Set("requests", c.requests)
        .Set("commands", c.commands)
        .Set("commands_refused", c.commands_refused)
        .Set("robots", view_->robot_count())
        .Set("poses", v.poses)
        .Set("robots_refused", v.robots_refused)
        .Set("bad_samples", bad_samples_)
        .SetIfAny("last_error", last_error_);
    return s;
  }

 protected:
  runtime::Result OnActivate(std::string* why) override {
    const auto& p = parameters();
    web::WebServerOptions options;
    options.bind_address = p.Get<std::string>("bind_address");
    options.port = static_cast<int>(p.Get<std::int64_t>("port"));
    options.allow_commands = p.Get<bool>("allow_commands");
    options.update_rate_hz = p.Get<double>("update_rate_hz");
    options.max_pages = static_cast<int>(p.Get<std::int64_t>("max_pages"));
    std::vector<std::string> namespaces;
    {
      std::stringstream list(p.Get<std::string>("namespaces"));
      for (std::string ns; std::getline(list, ns, ',');)
        if (!ns.empty()) namespaces.push_back(ns);
    }
    try {
      auto view = std::make_unique<web::FleetView>();
      auto subscriptions =
          std::make_unique<web::FleetSubscriptions>(participant(), *view, namespaces);
      auto server = std::make_unique<web::WebServer>(
          *view, options,
          [this](const std::string& ns, const std::string& component,
                 const std::string& transition) { return Command(ns, component, transition); });
      server->Start();
      std::lock_guard<std::mutex> lock(mutex_);
      view_ = std::move(view);
      subscriptions_ = std::move(subscriptions);
      server_ = std::move(server);
    } catch (const InputError& e) {
      *why = e.what();
      return runtime::Result::kFailure;
    }
    std::cerr << name() << ": web monitor on http://" << options.bind_address << ":"
              << server_->port() << "/" << (options.allow_commands ? " (commands allowed)" : "")
              << std::endl;
    worker_.Start([this](const auto& stop) { Run(stop); });
    return runtime::Result::kSuccess;
  }

  runtime::Result OnDeactivate(std::string*) override {
    worker_.Stop();
    if (server_) server_->Stop();
    std::lock_guard<std::mutex> lock(mutex_);
    server_.reset();
    subscriptions_.reset();
    view_.reset();
    clients_.clear();
    return runtime::Result::kSuccess;
  }

  runtime::Result OnShutdown(std::string* why) override { return OnDeactivate(why); }

 private:
  void Run(const std::atomic<bool>& stop) {
    while (!stop) {
      subscriptions_->Wait(std::chrono::milliseconds(5));
      subscriptions_->Poll();
      std::lock_guard<std::mutex> lock(mutex_);
      bad_samples_ = subscriptions_->bad_samples();
      last_error_ = subscriptions_->last_error();
    }
  }

  // On a server thread, one at a time (the server serialises commands).
  web::CommandResult Command(const std::string& ns, const std::string& component,
                             const std::string& transition) {
    if (!runtime::ParseTransition(transition))
      throw InputError("'" + transition +
                       "': expected configure, activate, deactivate, cleanup or shutdown");
    auto& client = clients_[ns];
    if (!client) client = std::make_unique<runtime::LifecycleClient>(participant(), ns);
    const auto timeout = std::chrono::milliseconds(
        static_cast<long long>(parameters().Get<double>("command_timeout_s") * 1000));
    const runtime::LifecycleClient::Answer answer = client->Send(component, transition, timeout);
    std::cerr << name() << ": " << transition << " " << (ns.empty() ? "" : "/" + ns) << "/"
              << component << " from the web page: " << (answer.success ? "done" : "refused")
              << ", " << answer.state << (answer.message.empty() ? "" : ", " + answer.message)
              << std::endl;
    return {answer.success, answer.state, answer.message};
  }

  std::unique_ptr<web::FleetView> view_;
  std::unique_ptr<web::FleetSubscriptions> subscriptions_;
  std::unique_ptr<web::WebServer> server_;
  std::map<std::string, std::unique_ptr<runtime::LifecycleClient>> clients_;  // by namespace
  mutable std::mutex mutex_;  // the members above against Status()
  std::uint64_t bad_samples_ = 0;
  std::string last_error_;
  // Last, so that it is destroyed first.
  runtime::Worker worker_;
};

}  // namespace zenith::components

ZENITH_REGISTER_COMPONENT(zenith::components::WebMonitorComponent, "zenith::WebMonitorComponent")
