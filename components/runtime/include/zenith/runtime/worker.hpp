// A component's background thread: started on activate, stopped (and joined) on
// deactivate. The body polls `stop` and returns when it is set; an exception escaping the
// body ends the thread and is kept for the component to report, never taking the process
// down. Declare it after everything the body uses: its destructor joins the thread.
#pragma once

#include <atomic>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace zenith::runtime {

class Worker {
 public:
  using Body = std::function<void(const std::atomic<bool>& stop)>;
  Worker() = default;
  ~Worker() { Stop(); }
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;

  void Start(Body body) {
    Stop();
    stop_ = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      error_.clear();
    }
    thread_ = std::thread([this, body = std::move(body)] {
      try {
        body(stop_);
      } catch (const std::exception& e) {
        Fail(e.what()[0] ? e.what() : "an exception without a message");
      } catch (...) {
        Fail("an exception that is not a std::exception");
      }
    });
  }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  // What ended the body with an exception; empty otherwise.
  std::string error() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_;
  }

 private:
  void Fail(const std::string& what) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = what;
  }
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::string error_;
  std::thread thread_;
};

}  // namespace zenith::runtime
