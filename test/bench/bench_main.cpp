// One benchmark process for every suite (detect_bench.cpp, calib_bench.cpp); after the
// table it prints each baseline's time over ours for the same arguments, measured in the
// same run.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace {

// Ours -> the baselines measured next to it (benchmark names before the first '/').
const std::map<std::string, std::vector<std::string>> kBaselines = {
    {"ZenithDetect", {"CvThreshold", "AprilTag3", "ArucoDetect"}},
    {"ZenithCalibrate", {"CvCalibrateCamera"}},
};

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& run : runs) {
      const std::string name = run.benchmark_name();
      const auto slash = name.find('/');
      times_[name.substr(0, slash)][slash == std::string::npos ? "" : name.substr(slash + 1)] =
          run.GetAdjustedRealTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\nratios, baseline time / our time, same run (> 1: ours is faster):\n");
    for (const auto& [ours, baselines] : kBaselines) {
      for (const auto& [args, our_time] : times_[ours]) {
        std::printf("  %-16s %-18s", ours.c_str(), args.c_str());
        for (const auto& baseline : baselines) {
          const auto& t = times_[baseline];
          const auto it = t.find(args);
          if (it != t.end()) std::printf("  %s %.2f", baseline.c_str(), it->second / our_time);
        }
        std::printf("\n");
      }
    }
  }

 private:
  std::map<std::string, std::map<std::string, double>> times_;
};

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // ours run on one thread; so do the baselines
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
