// The Hagisonic StarGazer serial protocol (STARGAZER_SERIAL.md): framing in both
// directions and the text of result frames. No I/O and no clock of its own: the emulator
// (emulator.hpp) and the serial port (components/serial) sit on either side.
//
// A frame is STX '~', a type character, a body of printable ASCII, ETX '`':
//   '@' read, '#' write or command (host to sensor); '!' acknowledgement, '$' value,
//   '^' result, '*' notification (sensor to host).
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace zenith::stargazer {

inline constexpr char kStx = '~';
inline constexpr char kEtx = '`';
// Longest frame accepted from a host, STX and ETX included; longer ones are discarded.
inline constexpr std::size_t kMaxFrameBytes = 64;
// A frame left unfinished this long is discarded.
inline constexpr std::chrono::milliseconds kFrameIdleLimit{2000};

struct Frame {
  char type = 0;     // '@', '#', ...
  std::string body;  // between the type and the ETX
  std::string Text() const { return std::string(1, kStx) + type + body + kEtx; }
};

// Cuts a byte stream from a host into frames by the rules of "Unknown and malformed input":
// bytes outside a frame are ignored; a '~' inside an unfinished frame restarts it; a frame
// longer than kMaxFrameBytes, holding a control or non-ASCII byte or a space (bodies are
// printable ASCII without spaces), or idle for more than kFrameIdleLimit before its ETX
// is discarded. Bytes may come one at a time or many frames
// at once.
class FrameReader {
 public:
  using Clock = std::chrono::steady_clock;
  struct Counters {
    std::uint64_t frames = 0;         // complete frames returned
    std::uint64_t ignored_bytes = 0;  // outside any frame
    std::uint64_t restarted = 0;      // a '~' inside a frame
    std::uint64_t too_long = 0;       // over kMaxFrameBytes
    std::uint64_t bad_bytes = 0;      // a control, non-ASCII or space byte in a frame
    std::uint64_t idle = 0;           // unfinished for longer than kFrameIdleLimit
    std::uint64_t Discarded() const { return restarted + too_long + bad_bytes + idle; }
  };

  // The frames the bytes complete, in order.
  std::vector<Frame> Feed(std::string_view bytes, Clock::time_point now);
  // Discards an unfinished frame that has been idle too long (call it now and then).
  void Expire(Clock::time_point now);
  const Counters& counters() const { return counters_; }

 private:
  enum class Phase { kOutside, kType, kBody, kSkipping };
  Phase phase_ = Phase::kOutside;
  Frame current_;
  std::size_t length_ = 0;  // bytes of the current frame so far, STX included
  Clock::time_point last_byte_{};
  Counters counters_;
};

// Numbers as the sensor writes them: truncated toward zero to two decimals, integer
// digits, '.', exactly two decimals, never padded. Signed: an explicit '+' or '-', and a
// value that truncates to zero is "+0.00". Unsigned: the magnitude, no sign.
std::string FormatSigned(double value);
std::string FormatUnsigned(double value);

// One landmark's record of a result frame: ID|ANGLE|X|Y|Z.
struct Record {
  int id = 0;
  double angle_deg = 0.0;  // already signed by the configured convention, in (-180, 180]
  double x_cm = 0.0;
  double y_cm = 0.0;
  double z_cm = 0.0;  // height of the landmark above the sensor, positive
};

enum class Dialect {
  kTwoId,     // firmware 03.x: ~^<count><records>`
  kSingleId,  // firmware 2.09: ~^<mode letter><record>`
};
std::optional<Dialect> ParseDialect(const std::string& name);  // "two_id", "single_id"
const char* ToString(Dialect dialect);

// A result frame. `lead` is what follows "~^": the record count ('1', '2') or 'Z' in
// two_id; the mode letter 'I', 'F' or 'Z' in single_id. Records are joined by '|'.
std::string ResultFrame(char lead, const std::vector<Record>& records);

// Notifications and acknowledgements (whole frames).
inline const std::string kDeadZoneFrame = "~*DeadZone`";
inline const std::string kParameterUpdateFrame = "~!ParameterUpdate`";
inline const std::string kMapDataSaveFrame = "~!MapDataSave`";
std::string MapIdFrame(int id);  // ~*MAPID|<id>`

}  // namespace zenith::stargazer
