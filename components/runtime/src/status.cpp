#include "zenith/runtime/status.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace zenith::runtime {

StatusReport& StatusReport::Set(const std::string& key, std::string value) {
  for (Value& v : values_) {
    if (v.key == key) {
      v.value = std::move(value);
      return *this;
    }
  }
  values_.push_back({key, std::move(value)});
  return *this;
}

StatusReport& StatusReport::Set(const std::string& key, double value) {
  if (!std::isfinite(value))
    return Set(key, std::string(std::isnan(value) ? "nan" : value > 0 ? "inf" : "-inf"));
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", value);
  return Set(key, std::string(text));
}

StatusReport& StatusReport::Raise(Level level, const std::string& why) {
  if (static_cast<int>(level) > static_cast<int>(level_)) level_ = level;
  summary_ = summary_.empty() ? why : summary_ + "; " + why;
  return *this;
}

std::optional<std::string> StatusReport::Get(const std::string& key) const {
  for (const Value& v : values_)
    if (v.key == key) return v.value;
  return std::nullopt;
}

std::optional<long long> StatusReport::Integer(const std::string& key) const {
  const auto text = Get(key);
  if (!text || text->empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const long long value = std::strtoll(text->c_str(), &end, 10);
  if (errno != 0 || *end != '\0') return std::nullopt;
  return value;
}

std::optional<double> StatusReport::Number(const std::string& key) const {
  const auto text = Get(key);
  if (!text || text->empty()) return std::nullopt;
  char* end = nullptr;
  const double value = std::strtod(text->c_str(), &end);
  if (*end != '\0') return std::nullopt;
  return value;
}

std::string StatusReport::ToText() const {
  std::string text = level_ == Level::kOk ? "" : std::string(ToString(level_)) + ": ";
  text += summary_;
  const char* separator = summary_.empty() ? "" : ": ";
  for (const Value& v : values_) {
    text += separator + v.key + "=" + v.value;
    separator = ", ";
  }
  return text;
}

const char* ToString(StatusReport::Level level) {
  switch (level) {
    case StatusReport::Level::kOk:
      return "OK";
    case StatusReport::Level::kWarn:
      return "WARN";
    case StatusReport::Level::kError:
      return "ERROR";
    case StatusReport::Level::kStale:
      return "STALE";
  }
  return "?";
}

}  // namespace zenith::runtime
