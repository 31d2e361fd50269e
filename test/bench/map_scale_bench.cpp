// Mapping at site scale: the warehouse of test/support/warehouse.hpp at 1x, 4x and 16x
// (100 landmarks / 2,000 frames up to 1,600 / 32,000), each built in a process of its own
// so that its peak memory is its own. Per stage: time and peak resident memory; per size:
// the map's error against the truth and how well the reported standard deviations cover
// it; across sizes: each stage's growth exponent (time ~ size^e, from the smallest to the
// largest size of the run: the ratio within one run, not an absolute time).
//
//   zenith_map_scale_bench [--scales 1,4,16] [--json FILE] [--max-shape-error-mm MM]
//                          [--max-exponent E] [--max-total-s S] [--seed N]
// With limits, it fails (exit 1) when a size's map misses landmarks or lacks standard
// deviations, its shape error exceeds MM (RMS), a stage's growth exponent exceeds E, or
// the largest size takes longer than S end to end.
// `--seed` draws another noise for the dots (default 1).
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "support/warehouse.hpp"
#include "zenith/geometry/pose.hpp"
#include "zenith/map/map_builder.hpp"

namespace {

using namespace zenith;

// Peak resident memory since the last reset, MB (Linux: VmHWM, reset through clear_refs).
double PeakRss_mb() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0.0;
}
void ResetPeakRss() { std::ofstream("/proc/self/clear_refs") << "5"; }

const char* kStages[] = {"chaining", "optimisation", "covariance", "total"};

struct Run {
  int scale = 0;
  std::map<std::string, double> values;  // "<stage>_s", "<stage>_mb", figures
};

// One size, in this process: key value lines on `out`.
void Measure(int scale, std::uint64_t seed, std::ostream& out) {
  const test::Warehouse w = test::MakeWarehouse(scale, 20, seed);
  std::size_t observations = 0;
  for (const auto& f : w.frames) observations += f.landmarks.size();
  map::MapBuildOptions options;
  options.reference_id = w.scene.map.landmarks.front().id;
  options.vet = false;  // a clean ceiling: nothing to vet, and vetting would time a rebuild
  ResetPeakRss();
  out << "input_mb " << PeakRss_mb() << "\n";
  auto last = std::chrono::steady_clock::now();
  const auto start = last;
  options.on_stage_end = [&](map::MapBuildStage stage) {
    const auto now = std::chrono::steady_clock::now();
    out << ToString(stage) << "_s " << std::chrono::duration<double>(now - last).count() << "\n"
        << ToString(stage) << "_mb " << PeakRss_mb() << "\n";
    last = now;
    ResetPeakRss();
  };
  const map::MapBuildResult r =
      map::BuildMap(w.frames, w.camera, w.robot, w.scene.map.landmark_types, options);
  out << "total_s " << std::chrono::duration<double>(last - start).count() << "\n";

  const test::MapError e = test::CompareWithTruth(w.scene.map, r.optimized);
  // The error is mostly the turn about the reference, one draw for the whole map, so the
  // standard deviations' coverage scatters from size to size.
  out << "turn_mrad " << 1e3 * e.turn_rad << "\n"
      << "shift_mm " << 1e3 * e.shift_m << "\n"
      << "shape_error_rms_mm " << 1e3 * e.shape_rms_m << "\n"
      << "shape_error_max_mm " << 1e3 * e.shape_max_m << "\n"
      << "error_xy_rms_mm " << 1e3 * e.xy_rms_m << "\n"
      << "error_xy_max_mm " << 1e3 * e.xy_max_m << "\n"
      << "error_z_rms_mm " << 1e3 * e.z_rms_m << "\n"
      << "with_std " << e.with_std << "\n"
      << "nees " << e.nees << "\n"
      << "within_2std " << e.within_2std << "\n";
  out << "landmarks " << r.summary.landmarks << "\n"
      << "truth_landmarks " << w.scene.map.landmarks.size() << "\n"
      << "frames " << w.frames.size() << "\n"
      << "observations " << observations << "\n"
      << "averaged_landmarks " << r.summary.averaged_landmarks << "\n"
      << "iterations " << r.summary.iterations << "\n"
      << "initial_rms_px " << r.summary.initial_rms_px << "\n"
      << "rms_px " << r.summary.final_rms_px << "\n";
}

Run MeasureInChild(int scale, std::uint64_t seed) {
  int fds[2];
  if (pipe(fds) != 0) std::abort();
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    std::ostringstream out;
    Measure(scale, seed, out);
    const std::string text = out.str();
    if (write(fds[1], text.data(), text.size()) != static_cast<ssize_t>(text.size())) _exit(2);
    _exit(0);
  }
  close(fds[1]);
  std::string text;
  char buffer[4096];
  for (ssize_t got; (got = read(fds[0], buffer, sizeof buffer)) > 0;) text.append(buffer, got);
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::cerr << "scale " << scale << ": the measuring process failed\n";
    std::exit(1);
  }
  Run run;
  run.scale = scale;
  std::istringstream in(text);
  for (std::string key; in >> key;) in >> run.values[key];
  return run;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> scales = {1, 4, 16};
  std::string json_path;
  double max_shape_error_mm = 0, max_exponent = 0, max_total_s = 0;  // 0: no limit
  std::uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--scales" && i + 1 < argc) {
      scales.clear();
      std::istringstream list(argv[++i]);
      for (std::string s; std::getline(list, s, ',');) scales.push_back(std::stoi(s));
    } else if (arg == "--seed" && i + 1 < argc) {
      seed = std::stoull(argv[++i]);
    } else if (arg == "--json" && i + 1 < argc) {
      json_path = argv[++i];
    } else if (arg == "--max-shape-error-mm" && i + 1 < argc) {
      max_shape_error_mm = std::stod(argv[++i]);
    } else if (arg == "--max-exponent" && i + 1 < argc) {
      max_exponent = std::stod(argv[++i]);
    } else if (arg == "--max-total-s" && i + 1 < argc) {
      max_total_s = std::stod(argv[++i]);
    } else {
      std::cerr << "usage: zenith_map_scale_bench [--scales 1,4,16] [--json FILE] "
                   "[--max-shape-error-mm MM] [--max-exponent E] [--max-total-s S] [--seed N]\n";
      return 2;
    }
  }
  std::vector<Run> runs;
  for (int scale : scales) {
    runs.push_back(MeasureInChild(scale, seed));
    const auto& v = runs.back().values;
    std::printf(
        "%3dx: %5.0f landmarks, %6.0f frames, %7.0f observations | chaining %7.2f s %6.0f MB | "
        "optimisation %7.2f s %6.0f MB (%2.0f it from %.1f px) | covariance %7.2f s %6.0f MB | "
        "total %7.2f s "
        "| error xy rms %.2f mm max %.2f mm (turn %.3f mrad, shift %.2f mm; shape rms %.2f mm max "
        "%.2f mm), z rms "
        "%.2f mm | NEES %.2f, within 2 std %.1f %%\n",
        runs.back().scale, v.at("landmarks"), v.at("frames"), v.at("observations"),
        v.at("chaining_s"), v.at("chaining_mb"), v.at("optimisation_s"), v.at("optimisation_mb"),
        v.at("iterations"), v.at("initial_rms_px"), v.at("covariance_s"), v.at("covariance_mb"),
        v.at("total_s"), v.at("error_xy_rms_mm"), v.at("error_xy_max_mm"), v.at("turn_mrad"),
        v.at("shift_mm"), v.at("shape_error_rms_mm"), v.at("shape_error_max_mm"),
        v.at("error_z_rms_mm"), v.at("nees"), 100 * v.at("within_2std"));
    std::fflush(stdout);
  }
  std::map<std::string, double> exponents;
  if (runs.size() >= 2) {
    const Run& a = runs.front();
    const Run& b = runs.back();
    const double size_ratio = b.values.at("observations") / a.values.at("observations");
    std::printf("growth exponents, %dx -> %dx (time ~ observations^e):", a.scale, b.scale);
    for (const char* stage : kStages) {
      const std::string key = std::string(stage) + "_s";
      exponents[stage] =
          std::log(b.values.at(key) / std::max(1e-9, a.values.at(key))) / std::log(size_ratio);
      std::printf(" %s %.2f", stage, exponents[stage]);
    }
    std::printf("\n");
  }
  if (!json_path.empty()) {
    std::ofstream json(json_path);
    json << "{\"runs\": [";
    for (std::size_t i = 0; i < runs.size(); ++i) {
      json << (i ? ", " : "") << "{\"scale\": " << runs[i].scale;
      for (const auto& [key, value] : runs[i].values) json << ", \"" << key << "\": " << value;
      json << "}";
    }
    json << "], \"exponents\": {";
    bool first = true;
    for (const auto& [stage, e] : exponents) {
      json << (first ? "" : ", ") << "\"" << stage << "\": " << e;
      first = false;
    }
    json << "}}\n";
  }
  int failures = 0;
  const auto check = [&](bool ok, const std::string& what) {
    if (!ok) {
      std::printf("FAIL: %s\n", what.c_str());
      ++failures;
    }
  };
  for (const Run& run : runs) {
    const auto& v = run.values;
    const std::string size = std::to_string(run.scale) + "x";
    check(v.at("landmarks") == v.at("truth_landmarks"), size + ": every landmark mapped");
    check(v.at("with_std") == v.at("truth_landmarks") - 1,
          size + ": every landmark but the reference has standard deviations");
    check(v.at("averaged_landmarks") == v.at("truth_landmarks") - 1,
          size + ": every landmark but the reference re-placed by relative-pose averaging");
    if (max_shape_error_mm > 0)
      check(v.at("shape_error_rms_mm") <= max_shape_error_mm,
            size + ": shape error RMS within " + std::to_string(max_shape_error_mm) + " mm");
  }
  if (max_exponent > 0)
    for (const auto& [stage, e] : exponents)
      check(e <= max_exponent,
            std::string(stage) + "'s growth exponent within " + std::to_string(max_exponent));
  if (max_total_s > 0 && !runs.empty())
    check(runs.back().values.at("total_s") <= max_total_s, std::to_string(runs.back().scale) +
                                                               "x end to end within " +
                                                               std::to_string(max_total_s) + " s");
  return failures ? 1 : 0;
}
