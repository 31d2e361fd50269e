// A serial line for a sensor that Zenith emulates: a real device (a UART or a USB-serial
// adapter), raw 8N1 at a baud rate with no flow control, or a pseudo-terminal made here
// whose slave side is published under a stable link name for clients that want a fixed
// path.
//
// A pseudo-terminal is put in raw mode before anyone opens it, and a descriptor of its
// slave side stays open here, so a client closing and reopening it causes no hang-up. All
// writes are non-blocking and whole frames only: a frame the line cannot take now is
// finished before anything else goes out, and a droppable frame (a measurement) is
// dropped, not queued, when no one is reading.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

namespace zenith::serial {

struct PortCounters {
  std::uint64_t frames_written = 0;
  std::uint64_t bytes_read = 0;
  std::uint64_t dropped_unread = 0;  // droppable frames dropped: the reader was behind
  std::uint64_t dropped_full = 0;    // frames dropped: the line was full
  std::uint64_t partial_writes = 0;  // frames the line took in more than one write
};

class SerialPort {
 public:
  // "pty:PATH": a new pseudo-terminal, its slave linked at PATH (replacing a stale link);
  // anything else: a device path. Throws InputError naming the path and the reason.
  static std::unique_ptr<SerialPort> Open(const std::string& spec, int baud);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  // What the host sent, waiting at most `timeout` for the first byte; empty when nothing.
  // Throws InputError when the line is gone (a device unplugged): reopen it.
  std::string Read(std::chrono::milliseconds timeout);
  // Writes one whole frame. A droppable frame is dropped (false) when more than
  // kMaxUnreadBytes are waiting for the reader, or the rest of an earlier frame is still
  // waiting for the line; other frames wait behind it (up to kMaxPendingBytes).
  bool WriteFrame(const std::string& frame, bool droppable);
  // Pushes out the rest of a frame the line took only in part.
  void Flush();
  // Sets the line's rate (a device; a pseudo-terminal has none). Throws InputError for a
  // rate the device refuses.
  void SetBaudRate(int baud);

  // Bytes written and not yet read by the client (a pseudo-terminal) or not yet sent (a
  // device).
  int Unread() const;
  const PortCounters& counters() const { return counters_; }
  // "pty /run/zenith/stargazer -> /dev/pts/3" or "/dev/ttyUSB0 at 115200 baud".
  std::string Describe() const;
  bool is_pty() const { return slave_fd_ >= 0; }

  // Measurements are dropped beyond this much unread: about 12 two-record result frames,
  // 1.2 s at 10 Hz, so a client that comes back finds little that is stale.
  static constexpr int kMaxUnreadBytes = 512;
  static constexpr std::size_t kMaxPendingBytes = 4096;

 private:
  SerialPort() = default;
  // Writes what the line takes of pending_; true when it is all out.
  bool WritePending();

  int fd_ = -1;        // the device, or the pty's master side
  int slave_fd_ = -1;  // a pty: its slave side, held open
  std::string link_;   // a pty: the published link
  std::string path_;   // the device, or the pty's slave
  int baud_ = 0;
  std::string pending_;  // the rest of a frame the line took in part, and what waits behind it
  PortCounters counters_;
};

// Sets a descriptor's input and output rate to `baud` (any rate: termios2 on Linux).
// Throws InputError when the device refuses it.
void SetLineRate(int fd, int baud, const std::string& path);

}  // namespace zenith::serial
