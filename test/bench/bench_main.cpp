// One benchmark process for every suite (detect_bench.cpp, calib_bench.cpp); after the
// table it prints each baseline's time over ours for the same arguments, measured in the
// same run. The host's speed drifts by up to 2x over seconds (a shared virtual machine),
// so `make bench` repeats every benchmark, interleaves the repetitions at random across
// benchmarks, and the ratios take each benchmark's fastest repetition: the one least
// disturbed, measured in the same stretch of time as its baseline's.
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
      if (run.run_type != Run::RT_Iteration || run.error_occurred) continue;
      // Seconds, whatever unit the benchmark displays.
      const double time = run.real_accumulated_time / static_cast<double>(run.iterations);
      double& best = times_[run.run_name.function_name][run.run_name.args];
      best = best > 0.0 ? std::min(best, time) : time;
    }
    // Repeated benchmarks show their aggregates only; the fastest repetitions are listed
    // at the end.
    std::vector<Run> shown;
    for (const auto& run : runs) {
      if (run.repetitions <= 1 || run.run_type == Run::RT_Aggregate) shown.push_back(run);
    }
    if (!shown.empty()) ConsoleReporter::ReportRuns(shown);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\nfastest repetition of each benchmark:\n");
    for (const auto& [function, by_args] : times_) {
      for (const auto& [args, time] : by_args)
        std::printf("  %-40s %12.1f us\n", (function + "/" + args).c_str(), time * 1e6);
    }
    std::printf(
        "\nratios, baseline time / our time, same run, fastest repetitions (> 1: ours is "
        "faster):\n");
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
