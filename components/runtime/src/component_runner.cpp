#include "zenith/runtime/component_runner.hpp"

#include <cstdio>
#include <future>
#include <memory>

namespace zenith::runtime {

StatusReport ComponentRunner::Snapshot::Report() const {
  StatusReport report = status;
  report.Set("state", ToString(state));
  if (running) {
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%.1f", running_s);
    report.Raise(StatusReport::Level::kWarn, std::string("busy: ") + ToString(*running) + " for " +
                                                 seconds +
                                                 " s (the component has not returned from it)");
    report.Set("transition_running_s", running_s);
  }
  if (!fault.empty()) {
    report.Raise(StatusReport::Level::kError, "stopped: " + fault);
    report.Set("fault", fault);
  }
  return report;
}

ComponentRunner::ComponentRunner(Component& component, dds::EndpointListener* graph,
                                 std::string ros_namespace, std::chrono::milliseconds status_period)
    : component_(component),
      graph_(graph),
      ros_namespace_(std::move(ros_namespace)),
      status_period_(status_period) {
  snapshot_.state = component_.state();
  thread_ = std::thread([this] { Loop(); });
}

ComponentRunner::~ComponentRunner() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

bool ComponentRunner::Submit(Transition transition, Done done, std::string* busy) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (task_ || quit_) {
      if (busy) {
        if (quit_) {
          *busy = "busy: the container is stopping";
        } else {
          char seconds[32];
          const double s =
              running_
                  ? std::chrono::duration<double>(std::chrono::steady_clock::now() - running_since_)
                        .count()
                  : 0.0;
          std::snprintf(seconds, sizeof seconds, "%.1f", s);
          *busy = std::string("busy: ") + ToString(task_->transition) +
                  (running_ ? std::string(" under way for ") + seconds + " s" : " waiting") +
                  "; try again when it has ended";
        }
      }
      return false;
    }
    task_ = Task{transition, std::move(done)};
  }
  changed_.notify_all();
  return true;
}

Result ComponentRunner::Run(Transition transition, std::string* message) {
  auto outcome = std::make_shared<std::promise<std::pair<Result, std::string>>>();
  std::future<std::pair<Result, std::string>> ended = outcome->get_future();
  {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return !task_; });
    task_ = Task{transition, [outcome](Result r, const std::string& m, State) {
                   outcome->set_value({r, m});
                 }};
  }
  changed_.notify_all();
  auto [result, text] = ended.get();
  if (message) *message = text;
  return result;
}

ComponentRunner::Snapshot ComponentRunner::Read() const {
  std::lock_guard<std::mutex> lock(mutex_);
  Snapshot s = snapshot_;
  s.state = component_.state();
  if (running_) {
    s.running = task_->transition;
    s.running_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - running_since_).count();
  }
  return s;
}

void ComponentRunner::Refresh(bool with_status) {
  std::string fault = component_.Fault();
  StatusReport status = with_status ? component_.Status() : StatusReport();
  std::lock_guard<std::mutex> lock(mutex_);
  snapshot_.fault = std::move(fault);
  if (with_status) snapshot_.status = std::move(status);
}

void ComponentRunner::Loop() {
  std::optional<dds::NodeScope> scope;
  if (graph_) scope.emplace(*graph_, ros_namespace_, component_.name());
  auto next_status = std::chrono::steady_clock::now();
  // Faults are looked at often (a dead worker is acted on within 20 ms), the status, which
  // may take a component's locks and format figures, every status period.
  constexpr std::chrono::milliseconds kFaultPeriod(20);
  for (;;) {
    Task task;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait_for(lock, kFaultPeriod, [&] { return quit_ || (task_ && !running_); });
      if (task_ && !running_) {
        running_ = true;
        running_since_ = std::chrono::steady_clock::now();
        task = *task_;
      } else if (quit_) {
        return;
      }
    }
    if (task.done) {
      std::string message;
      const Result result = component_.Apply(task.transition, &message);
      Refresh(true);
      next_status = std::chrono::steady_clock::now() + status_period_;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        task_.reset();
        running_ = false;
      }
      changed_.notify_all();
      // After the task is cleared: whoever waits for it sees the component idle.
      task.done(result, message, component_.state());
      continue;
    }
    const auto now = std::chrono::steady_clock::now();
    const bool with_status = now >= next_status;
    if (with_status) next_status = now + status_period_;
    Refresh(with_status);
  }
}

}  // namespace zenith::runtime
