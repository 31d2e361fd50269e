// What a component reports of its work, shaped as ROS 2's diagnostics
// (diagnostic_msgs/DiagnosticStatus): a level, a one-line summary and named values
// (counts, rates, latencies, the last error), which tools and tests read by key instead of
// parsing a sentence. The container publishes every component's report on rt/diagnostics
// (DiagnosticArray, where ROS 2's diagnostic tools look) and in its health report.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace zenith::runtime {

class StatusReport {
 public:
  // ROS 2's DiagnosticStatus levels, same numbers.
  enum class Level : std::uint8_t { kOk = 0, kWarn = 1, kError = 2, kStale = 3 };
  struct Value {
    std::string key;  // snake_case, with its unit where it has one: latency_p50_ms
    std::string value;
  };

  StatusReport() = default;
  explicit StatusReport(std::string summary, Level level = Level::kOk)
      : level_(level), summary_(std::move(summary)) {}

  // Adds a value, or replaces the one with the same key. Numbers are written as text (as
  // diagnostics carry them): integers exactly, others with 4 significant digits.
  StatusReport& Set(const std::string& key, std::string value);
  StatusReport& Set(const std::string& key, const char* value) {
    return Set(key, std::string(value ? value : ""));
  }
  StatusReport& Set(const std::string& key, bool value) {
    return Set(key, std::string(value ? "true" : "false"));
  }
  StatusReport& Set(const std::string& key, double value);
  template <typename Integer, typename = std::enable_if_t<std::is_integral_v<Integer> &&
                                                          !std::is_same_v<Integer, bool>>>
  StatusReport& Set(const std::string& key, Integer value) {
    return Set(key, std::to_string(value));
  }
  // Sets the value only when it is not empty (the last error, a fault).
  StatusReport& SetIfAny(const std::string& key, const std::string& value) {
    return value.empty() ? *this : Set(key, value);
  }
  // Raises the level to at least `level` and says why in the summary.
  StatusReport& Raise(Level level, const std::string& why);

  Level level() const { return level_; }
  const std::string& summary() const { return summary_; }
  const std::vector<Value>& values() const { return values_; }

  // The value under `key`; nullopt when there is none.
  std::optional<std::string> Get(const std::string& key) const;
  // The value as a whole number / a number; nullopt when absent or not one throughout.
  std::optional<long long> Integer(const std::string& key) const;
  std::optional<double> Number(const std::string& key) const;

  // One line for people and logs: "summary: key=value, key=value" (the level first when it
  // is not OK).
  std::string ToText() const;

 private:
  Level level_ = Level::kOk;
  std::string summary_;
  std::vector<Value> values_;
};

const char* ToString(StatusReport::Level level);  // OK, WARN, ERROR, STALE

}  // namespace zenith::runtime
