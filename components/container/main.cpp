// zenith_container LAUNCH.yaml: hosts the components a launch file lists (see
// zenith/runtime/container.hpp) until SIGINT or SIGTERM, then stops them cleanly.
// With ZENITH_HEALTH_FILE set, it writes the components' health there (atomically) with
// every status; `zenith_container --check-health FILE` reads it back, for a container
// engine's health check.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "zenith/io/files.hpp"
#include "zenith/runtime/container.hpp"
#include "zenith/runtime/memory.hpp"

namespace {

std::atomic<bool> g_stop{false};

// The first SIGINT or SIGTERM asks the components to stop; a second one exits at once.
extern "C" void OnSignal(int) {
  if (g_stop.exchange(true)) _exit(130);
}

// Once a stop is asked for, waits for `stopped` at most `timeout_s`; then exits with status
// 4, naming what had not stopped: a blocked component never keeps the process alive.
void WatchStop(const std::atomic<bool>& stopped, double timeout_s, const std::string& name) {
  while (!g_stop && !stopped) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!stopped && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (stopped) return;
  const std::string message = "zenith_container " + name + ": the components did not stop within " +
                              std::to_string(timeout_s) +
                              " s of the signal (stop_timeout_s); exiting with status 4\n";
  (void)!write(STDERR_FILENO, message.data(), message.size());
  std::_Exit(4);
}

int Usage() {
  std::cerr
      << "usage: zenith_container LAUNCH.yaml\n"
         "       zenith_container --list [LIBRARY...]   registered components and their "
         "parameters\n"
         "       zenith_container --check-health FILE [MAX_AGE_S]   exit 0 if the "
         "container that writes FILE is healthy (default max age 10 s)\n"
         "Runs the components the launch file lists until SIGINT or SIGTERM (exit 0), or\n"
         "until a component's worker dies with `on_fault: exit` in the launch file (exit 3).\n"
         "Component libraries are looked up in $ZENITH_COMPONENT_PATH, ../lib and the "
         "build tree.\n"
         "ZENITH_HEALTH_FILE: where to write the components' health with every status.\n";
  return 2;
}

constexpr const char* kHealthFormat = "zenith-health/1";

std::int64_t UnixNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void WriteHealth(const std::string& path, const zenith::runtime::Container& container) {
  std::string report;
  const bool healthy = container.Healthy(&report);
  std::ostringstream out;
  out << kHealthFormat << "\nupdated_unix_ns: " << UnixNowNs()
      << "\nhealthy: " << (healthy ? "true" : "false") << "\n"
      << report;
  try {
    zenith::WriteFileAtomic(path, out.str());
  } catch (const std::exception& e) {
    std::cerr << "zenith_container: health file: " << e.what() << "\n";
  }
}

// 0 when FILE is a fresh report of a healthy container; 1 with the reason otherwise.
int CheckHealth(const std::string& path, double max_age_s) {
  std::ifstream in(path);
  std::string format, key, healthy;
  std::int64_t updated_ns = 0;
  if (!in) {
    std::cerr << path << ": no health report (is ZENITH_HEALTH_FILE set for the container?)\n";
    return 1;
  }
  if (!std::getline(in, format) || format != kHealthFormat || !(in >> key >> updated_ns) ||
      key != "updated_unix_ns:" || !(in >> key >> healthy) || key != "healthy:") {
    std::cerr << path << ": not a " << kHealthFormat << " report\n";
    return 1;
  }
  const double age_s = static_cast<double>(UnixNowNs() - updated_ns) * 1e-9;
  std::string components((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (age_s > max_age_s) {
    std::cerr << path << ": last report " << age_s << " s ago (more than " << max_age_s
              << " s): the container is stuck or gone\n";
    return 1;
  }
  std::cout << (healthy == "true" ? "healthy" : "unhealthy") << components;
  return healthy == "true" ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace zenith::runtime;
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) return Usage();
  try {
    if (!std::strcmp(argv[1], "--list")) {
      std::vector<std::string> libraries(argv + 2, argv + argc);
      if (libraries.empty()) libraries.push_back("zenith_components");
      for (const auto& l : libraries) LoadComponentLibrary(l, ComponentLibraryDirs());
      for (const auto& type : Registry::Instance().TypeNames()) {
        const auto component = Registry::Instance().Create(type, "example");
        std::cout << type << "\n";
        std::istringstream lines(component->parameters().Describe());
        for (std::string line; std::getline(lines, line);) std::cout << "  " << line << "\n";
      }
      return 0;
    }
    if (!std::strcmp(argv[1], "--check-health")) {
      if (argc < 3 || argc > 4) return Usage();
      const double max_age_s = argc == 4 ? std::atof(argv[3]) : 10.0;
      if (!(max_age_s > 0)) {
        std::cerr << "zenith_container: --check-health: MAX_AGE_S must be a positive number of "
                     "seconds, got '"
                  << argv[3] << "'\n";
        return 2;
      }
      return CheckHealth(argv[2], max_age_s);
    }
    if (argc != 2) return Usage();
    struct sigaction action {};
    action.sa_handler = OnSignal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);

    TuneHeapForFrames();
    Container container(LoadLaunchFile(argv[1]), ComponentLibraryDirs());
    std::atomic<bool> stopped{false};
    std::thread watchdog(WatchStop, std::cref(stopped), container.launch().stop_timeout_s,
                         container.launch().name);
    struct JoinWatchdog {
      std::atomic<bool>& stopped;
      std::thread& thread;
      ~JoinWatchdog() {
        stopped = true;
        thread.join();
      }
    } join_watchdog{stopped, watchdog};
    container.Load();
    const auto failures = container.Start();
    for (const auto& f : failures) std::cerr << "zenith_container: " << f << "\n";
    std::string names;
    for (const auto* c : container.components())
      names += (names.empty() ? "" : ", ") + c->name() + " (" + ToString(c->state()) + ")";
    std::cerr << "zenith_container " << container.launch().name << ": " << names << "; domain "
              << container.launch().domain_id << ", namespace '" << container.launch().ros_namespace
              << "'\n";
    const char* health_file = std::getenv("ZENITH_HEALTH_FILE");
    if (health_file && *health_file) {
      container.Spin(g_stop, std::chrono::milliseconds(2000),
                     [&] { WriteHealth(health_file, container); });
    } else {
      container.Spin(g_stop);
    }
    container.Stop();
    if (health_file && *health_file) WriteHealth(health_file, container);
    std::cerr << "zenith_container " << container.launch().name << ": stopped\n";
    return container.faulted() ? 3 : 0;
  } catch (const std::exception& e) {
    std::cerr << "zenith_container: " << e.what() << "\n";
    return 1;
  }
}
