// The map server's intake at fleet scale: N robots (50) publish their observations at a
// rate (30 Hz) from another process, over loopback, to one mapper component in this one;
// the mapper keeps keyframes and rebuilds in the background as it would on site. Reports
// what was sent and received, kept and found redundant, the mapper process's CPU (one
// core = 100 %), per robot, and the rebuilds done meanwhile. Exit 1 when an observation
// sent was not received, or (with --max-cpu-per-robot) the intake costs more than that.
//
//   zenith_mapper_ingest_bench [--robots 50] [--rate-hz 30] [--seconds 20]
//                              [--rebuild-every N (0: no rebuilds)] [--max-cpu-per-robot %]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "support/test_domain.hpp"
#include "support/warehouse.hpp"
#include "zenith/messages/messages.hpp"
#include "zenith/messages/topics.hpp"
#include "zenith/runtime/container.hpp"

namespace {

using namespace zenith;
using Clock = std::chrono::steady_clock;
const std::string kConfig = "file://" ZENITH_SOURCE_DIR "/config/cyclonedds-loopback.xml";
const std::string kCalibration = ZENITH_SOURCE_DIR "/config/calibration/sim_640x480.yaml";

std::string RobotNamespace(int r) { return "robot" + std::to_string(r + 1); }

double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

// The fleet, in the child: each robot drives the warehouse from its own starting frame
// (the warehouse filmed at about 30 Hz). Writes "ready" when every robot's publisher is
// matched, then publishes for `seconds` and writes how many observations it sent.
int Publish(int domain, int robots, double rate_hz, double seconds, int ready_fd, int done_fd) {
  const test::Warehouse w = test::MakeWarehouse(1, 200);
  dds::Participant participant(domain, kConfig);
  std::vector<std::unique_ptr<dds::Publisher<zenith_msgs_msg_dds__LandmarkObservations_>>> out;
  for (int r = 0; r < robots; ++r)
    out.push_back(std::make_unique<dds::Publisher<zenith_msgs_msg_dds__LandmarkObservations_>>(
        participant, dds::RosTopicName(RobotNamespace(r), messages::topics::kObservations),
        dds::QosProfile::kState));
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  for (auto& p : out)
    while (p->Matched() == 0 && Clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (write(ready_fd, "r", 1) != 1) return 2;
  std::uint64_t sent = 0;
  const auto period = std::chrono::duration<double>(1.0 / rate_hz);
  const auto start = Clock::now();
  for (std::uint64_t tick = 0; Clock::now() - start < std::chrono::duration<double>(seconds);
       ++tick) {
    for (int r = 0; r < robots; ++r) {
      const auto& frame = w.frames[(tick + r * w.frames.size() / robots) % w.frames.size()];
      if (frame.landmarks.empty()) continue;
      messages::ObservationsMessage m(frame.landmarks, static_cast<std::int64_t>(tick), tick,
                                      "camera");
      out[r]->Write(m.get());
      ++sent;
    }
    std::this_thread::sleep_until(start + (tick + 1) * period);
  }
  const std::string text = std::to_string(sent);
  return write(done_fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) ? 0 : 2;
}

}  // namespace

int main(int argc, char** argv) {
  int robots = 50, rebuild_every = 30;
  double rate_hz = 30, seconds = 20, max_cpu_per_robot = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string arg = argv[i];
    if (arg == "--robots")
      robots = std::stoi(argv[i + 1]);
    else if (arg == "--rate-hz")
      rate_hz = std::stod(argv[i + 1]);
    else if (arg == "--seconds")
      seconds = std::stod(argv[i + 1]);
    else if (arg == "--rebuild-every")
      rebuild_every = std::stoi(argv[i + 1]);
    else if (arg == "--max-cpu-per-robot")
      max_cpu_per_robot = std::stod(argv[i + 1]);
    else {
      std::cerr << "usage: zenith_mapper_ingest_bench [--robots N] [--rate-hz R] [--seconds S] "
                   "[--rebuild-every N] [--max-cpu-per-robot %]\n";
      return 2;
    }
  }
  const int domain = test::LeaseTestDomain();
  int ready[2], done[2];
  if (pipe(ready) != 0 || pipe(done) != 0) return 2;
  const pid_t child = fork();  // before any DDS entity exists in this process
  // The mapper waits 3 s for each robot's own camera_info before it takes the file's
  // (frames until then are counted as without camera): measured after a warm-up.
  constexpr double kWarmUp_s = 4.0;
  if (child == 0) _exit(Publish(domain, robots, rate_hz, kWarmUp_s + seconds, ready[1], done[1]));
  close(ready[1]);
  close(done[1]);

  runtime::LoadComponentLibrary(ZENITH_COMPONENTS_LIBRARY, {});
  runtime::ComponentContext context{std::make_shared<dds::Participant>(domain, kConfig), ""};
  const std::string map_file = (std::filesystem::temp_directory_path() /
                                ("ingest_map_" + std::to_string(getpid()) + ".yaml"))
                                   .string();
  std::string namespaces;
  for (int r = 0; r < robots; ++r) namespaces += (r ? " " : "") + RobotNamespace(r);
  auto mapper = runtime::Registry::Instance().Create("zenith::MapperComponent", "mapper");
  mapper->parameters().LoadYaml(
      "{map_file: " + map_file + ", calibration: " + kCalibration + ", namespaces: '" + namespaces +
          "', rebuild_every: " + std::to_string(rebuild_every > 0 ? rebuild_every : 1000000) + "}",
      "bench");
  mapper->Bind(context);
  std::string why;
  if (mapper->Apply(runtime::Transition::kConfigure, &why) != runtime::Result::kSuccess ||
      mapper->Apply(runtime::Transition::kActivate, &why) != runtime::Result::kSuccess) {
    std::cerr << "mapper: " << why << "\n";
    return 2;
  }
  char byte;
  if (read(ready[0], &byte, 1) != 1) {
    std::cerr << "the publisher did not start\n";
    return 2;
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(kWarmUp_s));
  const auto before = mapper->Status();
  const double cpu0 = CpuSeconds();
  const auto t0 = Clock::now();
  std::string sent_text;
  char buffer[64];
  for (ssize_t got; (got = read(done[0], buffer, sizeof buffer)) > 0;)
    sent_text.append(buffer, got);
  int status = 0;
  waitpid(child, &status, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the last ones in flight
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  const double cpu = (CpuSeconds() - cpu0) / elapsed;
  const auto after = mapper->Status();
  mapper->Apply(runtime::Transition::kShutdown, &why);
  std::filesystem::remove(map_file);
  std::filesystem::remove(map_file + ".version");
  std::filesystem::remove(map_file + ".bak");

  const auto count = [](const runtime::StatusReport& s, const char* key) {
    return s.Integer(key).value_or(0);
  };
  const long long sent = sent_text.empty() ? -1 : std::stoll(sent_text);
  const long long received = count(after, "frames_received");
  const long long without_camera = count(after, "frames_without_camera");
  std::printf(
      "%d robots at %.0f Hz for %.0f s after a warm-up: %lld observations sent, %lld received "
      "(%lld while the "
      "mapper awaited their camera_info), %lld kept, %lld redundant, %lld dropped, %lld lost\n",
      robots, rate_hz, seconds, sent, received, without_camera, count(after, "frames_kept"),
      count(after, "frames_redundant"), count(after, "frames_dropped"),
      count(after, "observations_lost"));
  std::printf(
      "mapper process CPU over the last %.1f s: %.1f %% of a core, %.2f %% per robot; versions "
      "%lld, of which local updates %lld (last global solve %.2f s, last local update %.2f s, "
      "%lld landmarks)\n",
      elapsed, 100 * cpu, 100 * cpu / robots, count(after, "rebuilds") - count(before, "rebuilds"),
      count(after, "local_updates") - count(before, "local_updates"),
      after.Number("last_rebuild_s").value_or(0.0),
      after.Number("last_local_update_s").value_or(0.0), count(after, "map_landmarks"));
  int failures = 0;
  if (received != sent) {
    std::printf("FAIL: %lld observations sent, %lld received\n", sent, received);
    ++failures;
  }
  if (max_cpu_per_robot > 0 && 100 * cpu / robots > max_cpu_per_robot) {
    std::printf("FAIL: %.2f %% of a core per robot, more than %.2f %%\n", 100 * cpu / robots,
                max_cpu_per_robot);
    ++failures;
  }
  return failures ? 1 : 0;
}
