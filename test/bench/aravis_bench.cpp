// Sustained acquisition over loopback from Aravis's GigE Vision fake camera (the
// arv-fake-gv-camera-0.8 process), next to Aravis's own arv-camera-test-0.8 on the same
// camera settings in the same run: frames per second, frames dropped (gaps in the
// camera's frame ids, incomplete frames), CPU used by the acquiring process.
// usage: zenith_aravis_bench [--seconds S]   (default 60)
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <regex>
#include <string>
#include <thread>

#include "zenith/camera/aravis_source.hpp"
#include "zenith/io/error.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double CpuSeconds(const rusage& u) {
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

pid_t StartFakeCamera(const std::string& serial) {
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    execlp("arv-fake-gv-camera-0.8", "arv-fake-gv-camera-0.8", "-i", "127.0.0.1", "-s",
           serial.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

struct Result {
  double fps = 0, cpu_percent = 0;
  unsigned long long frames = 0, dropped = 0;
};

Result Ours(const std::string& serial, int width, int height, double rate, double seconds) {
  zenith::camera::AravisOptions o;
  o.camera = serial;
  o.region = std::array<int, 4>{0, 0, width, height};
  o.frame_rate_hz = rate;
  o.packet_size = 8192;
  std::unique_ptr<zenith::camera::AravisSource> source;
  for (int attempt = 0; attempt < 50 && !source; ++attempt) {
    try {
      source = std::make_unique<zenith::camera::AravisSource>(o);
    } catch (const zenith::InputError&) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));  // camera starting
    }
  }
  Result r;
  if (!source) return r;
  rusage before{}, after{};
  getrusage(RUSAGE_SELF, &before);
  const auto start = Clock::now();
  std::uint64_t previous_id = 0;
  while (Clock::now() - start < std::chrono::duration<double>(seconds)) {
    if (auto f = source->Next()) {
      // GigE Vision 1.x frame ids are 16 bit and wrap (skipping 0).
      const std::uint64_t id = f->device_frame_id;
      if (r.frames > 0) {
        const std::uint64_t step = id > previous_id ? id - previous_id : id + 65535 - previous_id;
        if (step > 1 && step < 10000) r.dropped += step - 1;
      }
      previous_id = id;
      ++r.frames;
    }
  }
  const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  getrusage(RUSAGE_SELF, &after);
  r.fps = r.frames / elapsed;
  r.cpu_percent = 100 * (CpuSeconds(after) - CpuSeconds(before)) / elapsed;
  r.dropped += source->Statistics().failed;
  return r;
}

Result AravisTool(const std::string& serial, int width, int height, double rate, double seconds) {
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return {};
  const std::string id = "Aravis-Fake-" + serial, w = std::to_string(width),
                    h = std::to_string(height), f = std::to_string(rate);
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(pipe_fds[1], 1);
    dup2(pipe_fds[1], 2);
    execlp("arv-camera-test-0.8", "arv-camera-test-0.8", "-n", id.c_str(), "-f", f.c_str(), "-w",
           w.c_str(), "-h", h.c_str(), "--no-packet-socket", "-i", "8192", "-a",
           static_cast<char*>(nullptr));
    _exit(127);
  }
  close(pipe_fds[1]);
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds + 1));
  kill(pid, SIGINT);
  std::string output;
  char buffer[4096];
  for (ssize_t n; (n = read(pipe_fds[0], buffer, sizeof buffer)) > 0;) output.append(buffer, n);
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  Result r;
  std::smatch m;
  unsigned long long failures = 0;
  if (std::regex_search(output, m, std::regex(R"(n_completed_buffers\s*=\s*(\d+))")))
    r.frames = std::stoull(m[1]);
  if (std::regex_search(output, m, std::regex(R"(n_failures\s*=\s*(\d+))")))
    failures = std::stoull(m[1]);
  r.dropped = failures;
  r.fps = r.frames / (seconds + 1);
  r.cpu_percent = 100 * CpuSeconds(usage) / (seconds + 1);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 60;
  if (argc == 3 && !std::strcmp(argv[1], "--seconds")) seconds = std::atof(argv[2]);
  struct Case {
    int width, height;
    double rate;
  };
  int failures = 0;
  std::printf("Acquisition over loopback from arv-fake-gv-camera-0.8, %.0f s per run\n", seconds);
  std::printf("  %-22s %-28s %9s %9s %9s %8s\n", "camera", "receiver", "frames", "fps", "dropped",
              "CPU %");
  int k = 0;
  for (const Case c : {Case{640, 480, 60}, Case{1280, 1024, 60}}) {
    const std::string serial = "ZENB" + std::to_string(k++);
    const pid_t camera = StartFakeCamera(serial);
    const Result ours = Ours(serial, c.width, c.height, c.rate, seconds);
    const Result tool = AravisTool(serial, c.width, c.height, c.rate, seconds);
    kill(camera, SIGKILL);
    waitpid(camera, nullptr, 0);
    char what[64];
    std::snprintf(what, sizeof what, "%dx%d at %.0f fps", c.width, c.height, c.rate);
    std::printf("  %-22s %-28s %9llu %9.1f %9llu %8.1f\n", what, "zenith AravisSource", ours.frames,
                ours.fps, ours.dropped, ours.cpu_percent);
    std::printf("  %-22s %-28s %9llu %9.1f %9llu %8.1f\n", "", "arv-camera-test-0.8 -a",
                tool.frames, tool.fps, tool.dropped, tool.cpu_percent);
    if (ours.frames == 0) ++failures;
  }
  return failures ? 1 : 0;
}
