// Quantiles of a stream of positive measures (errors, latencies) in bounded memory: a
// histogram with logarithmic bins, so every quantile is known to 1 % of its value however
// long the stream runs (a monitor watching a robot for weeks keeps 3,000 counters, not
// every value). Values at or below `lowest` share the first bin; the exact maximum is kept.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace zenith::stats {

class LogHistogram {
 public:
  // Bins cover [lowest, highest] with a relative width of `relative_bin`.
  explicit LogHistogram(double lowest = 1e-7, double highest = 1e4, double relative_bin = 0.01)
      : lowest_(lowest),
        log_step_(std::log1p(relative_bin)),
        counts_(static_cast<std::size_t>(std::ceil(std::log(highest / lowest) / log_step_)) + 2) {}

  void Add(double value) {
    if (!std::isfinite(value)) return;
    ++count_;
    max_ = std::max(max_, value);
    ++counts_[Bin(value)];
  }
  std::uint64_t count() const { return count_; }
  double max() const { return count_ ? max_ : std::numeric_limits<double>::quiet_NaN(); }

  // The value below which a fraction q of the values lie (to the bin's precision); NaN
  // when empty.
  double Quantile(double q) const {
    if (count_ == 0) return std::numeric_limits<double>::quiet_NaN();
    const auto rank = static_cast<std::uint64_t>(std::clamp(q, 0.0, 1.0) * (count_ - 1));
    if (rank + 1 == count_) return max_;  // the largest value is known exactly
    std::uint64_t seen = 0;
    for (std::size_t b = 0; b < counts_.size(); ++b) {
      seen += counts_[b];
      if (seen > rank) return std::min(max_, BinCentre(b));
    }
    return max_;
  }

 private:
  std::size_t Bin(double value) const {
    if (value <= lowest_) return 0;
    const auto b = static_cast<std::size_t>(std::log(value / lowest_) / log_step_) + 1;
    return std::min(b, counts_.size() - 1);
  }
  double BinCentre(std::size_t b) const {
    if (b == 0) return lowest_;
    return lowest_ * std::exp((static_cast<double>(b) - 0.5) * log_step_);
  }

  double lowest_, log_step_;
  std::vector<std::uint64_t> counts_;
  std::uint64_t count_ = 0;
  double max_ = -std::numeric_limits<double>::infinity();
};

}  // namespace zenith::stats
