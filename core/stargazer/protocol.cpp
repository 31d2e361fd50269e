#include "zenith/stargazer/protocol.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace zenith::stargazer {

std::vector<Frame> FrameReader::Feed(std::string_view bytes, Clock::time_point now) {
  std::vector<Frame> frames;
  for (const char c : bytes) {
    const auto byte = static_cast<unsigned char>(c);
    if (phase_ != Phase::kOutside && phase_ != Phase::kSkipping &&
        now - last_byte_ > kFrameIdleLimit) {
      ++counters_.idle;
      phase_ = Phase::kOutside;
    }
    last_byte_ = now;
    if (c == kStx) {
      if (phase_ == Phase::kType || phase_ == Phase::kBody) ++counters_.restarted;
      phase_ = Phase::kType;
      current_ = Frame{};
      length_ = 1;
      continue;
    }
    if (phase_ == Phase::kOutside) {
      ++counters_.ignored_bytes;
      continue;
    }
    if (phase_ == Phase::kSkipping) {
      // The rest of a discarded frame, up to its ETX; a '~' (above) starts the next.
      if (c == kEtx) phase_ = Phase::kOutside;
      continue;
    }
    ++length_;
    if (byte <= 0x20 || byte > 0x7e) {  // bodies are printable ASCII without spaces
      ++counters_.bad_bytes;
      phase_ = Phase::kSkipping;
      continue;
    }
    if (length_ > kMaxFrameBytes) {
      ++counters_.too_long;
      phase_ = c == kEtx ? Phase::kOutside : Phase::kSkipping;
      continue;
    }
    if (phase_ == Phase::kType) {
      if (c == kEtx) {  // "~`": no type, nothing to answer
        ++counters_.bad_bytes;
        phase_ = Phase::kOutside;
        continue;
      }
      current_.type = c;
      phase_ = Phase::kBody;
      continue;
    }
    if (c == kEtx) {
      frames.push_back(std::move(current_));
      current_ = Frame{};
      ++counters_.frames;
      phase_ = Phase::kOutside;
      continue;
    }
    current_.body += c;
  }
  return frames;
}

void FrameReader::Expire(Clock::time_point now) {
  if ((phase_ == Phase::kType || phase_ == Phase::kBody) && now - last_byte_ > kFrameIdleLimit) {
    ++counters_.idle;
    phase_ = Phase::kOutside;
  }
}

namespace {

// Hundredths, truncated toward zero. A value within 1e-6 of a hundredth counts as that
// hundredth: 35.07 is stored as 35.069999..., and the sensor's 35.07 is what it means.
long long Hundredths(double value) {
  const double scaled = value * 100.0;
  const double nearest = std::round(scaled);
  if (std::abs(scaled - nearest) < 1e-6 * std::max(1.0, std::abs(scaled)))
    return static_cast<long long>(nearest);
  return static_cast<long long>(std::trunc(scaled));
}

std::string Digits(long long hundredths) {
  char text[40];
  std::snprintf(text, sizeof text, "%lld.%02lld", hundredths / 100, hundredths % 100);
  return text;
}

}  // namespace

std::string FormatSigned(double value) {
  if (!std::isfinite(value)) value = 0.0;
  const long long h = Hundredths(value);
  return (h < 0 ? "-" : "+") + Digits(std::llabs(h));
}

std::string FormatUnsigned(double value) {
  if (!std::isfinite(value)) value = 0.0;
  return Digits(std::llabs(Hundredths(value)));
}

std::optional<Dialect> ParseDialect(const std::string& name) {
  if (name == "two_id") return Dialect::kTwoId;
  if (name == "single_id") return Dialect::kSingleId;
  return std::nullopt;
}

const char* ToString(Dialect dialect) {
  return dialect == Dialect::kTwoId ? "two_id" : "single_id";
}

std::string ResultFrame(char lead, const std::vector<Record>& records) {
  std::string text = "~^";
  text += lead;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const Record& r = records[i];
    if (i > 0) text += '|';
    text += std::to_string(r.id) + '|' + FormatSigned(r.angle_deg) + '|' + FormatSigned(r.x_cm) +
            '|' + FormatSigned(r.y_cm) + '|' + FormatUnsigned(r.z_cm);
  }
  return text + kEtx;
}

std::string MapIdFrame(int id) { return "~*MAPID|" + std::to_string(id) + kEtx; }

}  // namespace zenith::stargazer
