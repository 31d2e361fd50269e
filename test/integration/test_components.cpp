// Components that misbehave on purpose, loaded by containers in
// test/integration/container_test.sh and lifecycle_dds_test.cpp (libraries: [this module]):
//   zenith::test::DyingWorker         its worker throws std::bad_alloc 100 ms after activation
//   zenith::test::StuckOnDeactivate   deactivation returns after block_s (default an hour)
#include <chrono>
#include <new>
#include <thread>

#include "zenith/runtime/component.hpp"
#include "zenith/runtime/worker.hpp"

namespace zenith::test {

class DyingWorker final : public runtime::Component {
 public:
  explicit DyingWorker(std::string name) : Component(std::move(name)) {}
  std::string Fault() const override { return worker_.error(); }
  runtime::StatusReport Status() const override {
    return runtime::StatusReport(worker_.error().empty() ? "working" : "worker ended");
  }

 protected:
  runtime::Result OnActivate(std::string*) override {
    worker_.Start([](const std::atomic<bool>& stop) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (!stop) throw std::bad_alloc();
    });
    return runtime::Result::kSuccess;
  }
  runtime::Result OnDeactivate(std::string*) override {
    worker_.Stop();
    return runtime::Result::kSuccess;
  }

 private:
  runtime::Worker worker_;
};

class StuckOnDeactivate final : public runtime::Component {
 public:
  explicit StuckOnDeactivate(std::string name) : Component(std::move(name)) {
    parameters().Declare({"block_s", 3600.0, "how long deactivation takes", 0.0, 86400.0});
  }
  runtime::StatusReport Status() const override { return runtime::StatusReport("ready to block"); }

 protected:
  runtime::Result OnDeactivate(std::string*) override {
    std::this_thread::sleep_for(std::chrono::duration<double>(parameters().Get<double>("block_s")));
    return runtime::Result::kSuccess;
  }
};

}  // namespace zenith::test

ZENITH_REGISTER_COMPONENT(zenith::test::DyingWorker, "zenith::test::DyingWorker")
ZENITH_REGISTER_COMPONENT(zenith::test::StuckOnDeactivate, "zenith::test::StuckOnDeactivate")
