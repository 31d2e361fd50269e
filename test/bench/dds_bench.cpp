// DDS figures between two processes on loopback, next to Cyclone's own ddsperf in the
// same run:
//   - Pose round trip (ping -> pong -> ping), p50 and p99, against `ddsperf ping/pong`;
//   - throughput of 640x480 8-bit Image samples (best effort, as the camera publishes).
// usage: zenith_dds_bench [--seconds S]   (children: zenith_dds_bench pong|images DOMAIN)
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <opencv2/core.hpp>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "support/test_domain.hpp"
#include "zenith/messages/messages.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using namespace zenith;
const std::string kConfig = "file://" ZENITH_SOURCE_DIR "/config/cyclonedds-loopback.xml";
std::string g_self;

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

pid_t Spawn(const std::vector<std::string>& argv) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    _exit(127);
  }
  return pid;
}

// Child: echoes every Pose from rt/bench/ping to rt/bench/pong until killed.
int Pong(dds_domainid_t domain) {
  dds::Participant p(domain, kConfig);
  dds::Subscriber<zenith_msgs_msg_dds__Pose_> in(p, "rt/bench/ping", dds::QosProfile::kState);
  dds::Publisher<zenith_msgs_msg_dds__Pose_> out(p, "rt/bench/pong", dds::QosProfile::kState);
  for (;;) {
    if (!in.Wait(std::chrono::seconds(1))) continue;
    in.TakeEach(
        [&](const zenith_msgs_msg_dds__Pose_& s, const dds_sample_info_t&) { out.Write(s); });
  }
}

// Child: publishes 640x480 images as fast as it can for `seconds`.
int Images(dds_domainid_t domain, double seconds) {
  dds::Participant p(domain, kConfig);
  dds::Publisher<zenith_msgs_msg_dds__Image_> out(p, "rt/bench/image", dds::QosProfile::kImage);
  cv::Mat image(480, 640, CV_8UC1);
  cv::randu(image, 0, 255);
  const auto wait_end = Clock::now() + std::chrono::seconds(10);
  while (out.Matched() == 0 && Clock::now() < wait_end)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::uint64_t sent = 0;
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    messages::ImageMessage m(image, sent++, 0, messages::NowNs(), "camera");
    out.Write(m.get());
  }
  std::printf("%llu\n", static_cast<unsigned long long>(sent));
  return 0;
}

struct Latency {
  double p50_us, p99_us;
  std::size_t samples;
};

Latency PoseRoundTrip(dds_domainid_t domain, double seconds) {
  const pid_t child = Spawn({g_self, "pong", std::to_string(domain)});
  dds::Participant p(domain, kConfig);
  dds::Publisher<zenith_msgs_msg_dds__Pose_> out(p, "rt/bench/ping", dds::QosProfile::kState);
  dds::Subscriber<zenith_msgs_msg_dds__Pose_> in(p, "rt/bench/pong", dds::QosProfile::kState);
  const auto wait_end = Clock::now() + std::chrono::seconds(10);
  while ((out.Matched() == 0 || in.Matched() == 0) && Clock::now() < wait_end)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  localize::RobotPose pose;
  pose.landmarks_used = {2, 4, 16};
  std::vector<double> rtt_us;
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  std::uint64_t sequence = 0;
  while (Clock::now() < end) {
    pose.time_ns = static_cast<std::int64_t>(++sequence);
    messages::PoseMessage m(pose, {}, 1);
    const auto sent = Clock::now();
    out.Write(m.get());
    bool back = false;
    while (!back && in.Wait(std::chrono::milliseconds(500))) {
      in.TakeEach([&](const zenith_msgs_msg_dds__Pose_& s, const dds_sample_info_t&) {
        if (messages::FromStamp(s.header.stamp) == pose.time_ns) back = true;
      });
    }
    if (back)
      rtt_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - sent).count());
  }
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  return {Quantile(rtt_us, 0.5), Quantile(rtt_us, 0.99), rtt_us.size()};
}

// ddsperf ping/pong on the same loopback configuration, triggered by `mode` (listener:
// ddsperf's default, the sample handled on Cyclone's receive thread; waitset: a thread of
// its own wakes up, as our components do). Its per-second lines give the round-trip 50%
// and 99% (the median of those lines is taken).
Latency DdsperfRoundTrip(dds_domainid_t domain, double seconds, const std::string& mode) {
  setenv("CYCLONEDDS_URI", kConfig.c_str(), 1);
  const std::string duration = std::to_string(static_cast<int>(seconds) + 2);
  const std::string domain_option = std::to_string(domain);
  const pid_t pong = fork();
  if (pong == 0) {
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    execlp("ddsperf", "ddsperf", "-D", duration.c_str(), "-i", domain_option.c_str(), "pong",
           mode.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::string command = "ddsperf -D " + std::to_string(static_cast<int>(seconds)) + " -i " +
                        domain_option + " ping " + mode + " 2>&1";
  FILE* out = popen(command.c_str(), "r");
  std::vector<double> p50, p99;
  std::size_t count = 0;
  if (out) {
    char line[1024];
    const std::regex pattern(R"(50% ([0-9.]+)us .*99% ([0-9.]+)us .*cnt ([0-9]+))");
    while (std::fgets(line, sizeof line, out)) {
      std::cmatch m;
      if (std::regex_search(line, m, pattern)) {
        p50.push_back(std::stod(m[1]));
        p99.push_back(std::stod(m[2]));
        count += std::stoul(m[3]);
      }
    }
    pclose(out);
  }
  kill(pong, SIGKILL);
  waitpid(pong, nullptr, 0);
  return {Quantile(p50, 0.5), Quantile(p99, 0.5), count};
}

}  // namespace

int main(int argc, char** argv) {
  g_self = argv[0];
  if (argc >= 3 && !std::strcmp(argv[1], "pong")) return Pong(std::atoi(argv[2]));
  if (argc >= 4 && !std::strcmp(argv[1], "images"))
    return Images(std::atoi(argv[2]), std::atof(argv[3]));
  double seconds = 5;
  if (argc == 3 && !std::strcmp(argv[1], "--seconds")) seconds = std::atof(argv[2]);
  const dds_domainid_t domain = test::LeaseTestDomain();

  const Latency ours = PoseRoundTrip(domain, seconds);
  const Latency waitset = DdsperfRoundTrip(domain, seconds, "waitset");
  const Latency listener = DdsperfRoundTrip(domain, seconds, "listener");
  std::printf("Round trip between two processes (loopback), %.0f s each:\n", seconds);
  const auto row = [](const char* what, const Latency& l) {
    std::printf("  %-34s p50 %8.1f us   p99 %8.1f us   (%zu samples)\n", what, l.p50_us, l.p99_us,
                l.samples);
  };
  row("zenith Pose, waitset", ours);
  row("ddsperf ping/pong, waitset", waitset);
  row("ddsperf ping/pong, listener", listener);
  std::printf("  ratio zenith / ddsperf waitset     p50 %8.2f      p99 %8.2f\n",
              ours.p50_us / waitset.p50_us, ours.p99_us / waitset.p99_us);

  // Images: a child publishes as fast as it can; we count what arrives.
  const std::string child_seconds = std::to_string(seconds);
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return 1;
  const pid_t child = fork();
  if (child == 0) {
    dup2(pipe_fds[1], 1);
    execl(g_self.c_str(), g_self.c_str(), "images", std::to_string(domain).c_str(),
          child_seconds.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  close(pipe_fds[1]);
  dds::Participant p(domain, kConfig);
  dds::Subscriber<zenith_msgs_msg_dds__Image_> in(p, "rt/bench/image", dds::QosProfile::kImage);
  std::uint64_t received = 0;
  std::uint64_t bytes = 0;
  Clock::time_point first{}, last{};
  for (;;) {
    int status = 0;
    if (!in.Wait(std::chrono::milliseconds(200))) {
      if (waitpid(child, &status, WNOHANG) == child) break;
      continue;
    }
    in.TakeEach([&](const zenith_msgs_msg_dds__Image_& m, const dds_sample_info_t&) {
      if (received == 0) first = Clock::now();
      last = Clock::now();
      ++received;
      bytes += m.data._length;
    });
  }
  char sent_text[64] = {};
  const ssize_t n = read(pipe_fds[0], sent_text, sizeof sent_text - 1);
  const double sent = n > 0 ? std::atof(sent_text) : 0;
  const double span = std::chrono::duration<double>(last - first).count();
  std::printf("640x480 8-bit Image samples, best effort, one publisher flat out for %.0f s:\n",
              seconds);
  std::printf("  sent %.0f, received %llu (%.1f %%), %.0f frames/s, %.0f MB/s\n", sent,
              static_cast<unsigned long long>(received), sent > 0 ? 100.0 * received / sent : 0,
              span > 0 ? received / span : 0, span > 0 ? bytes / span / 1e6 : 0);
  return ours.samples > 0 && received > 0 ? 0 : 1;
}
