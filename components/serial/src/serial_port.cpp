#include "zenith/serial/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "zenith/io/error.hpp"

namespace zenith::serial {

namespace {

std::string Why() { return std::strerror(errno); }

// Raw 8N1, no flow control, no echo, no line discipline; reads return what has arrived.
void MakeRaw(int fd, const std::string& path) {
  termios tio{};
  if (tcgetattr(fd, &tio) != 0)
    throw InputError(path + ": not a terminal (" + Why() +
                     "); expected a serial device or pty:PATH");
  cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(PARENB | CSTOPB | CSIZE | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (tcsetattr(fd, TCSANOW, &tio) != 0)
    throw InputError(path + ": cannot set raw 8N1 (" + Why() + ")");
}

}  // namespace

std::unique_ptr<SerialPort> SerialPort::Open(const std::string& spec, int baud) {
  std::unique_ptr<SerialPort> port(new SerialPort());
  port->baud_ = baud;
  if (spec.rfind("pty:", 0) == 0) {
    port->link_ = spec.substr(4);
    if (port->link_.empty()) throw InputError("device 'pty:': expected pty:PATH, a link to make");
    port->fd_ = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (port->fd_ < 0 || grantpt(port->fd_) != 0 || unlockpt(port->fd_) != 0)
      throw InputError("cannot make a pseudo-terminal (" + Why() + ")");
    char name[PATH_MAX];
    if (ptsname_r(port->fd_, name, sizeof name) != 0)
      throw InputError("cannot name the pseudo-terminal (" + Why() + ")");
    port->path_ = name;
    port->slave_fd_ = open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (port->slave_fd_ < 0) throw InputError(port->path_ + ": cannot open (" + Why() + ")");
    MakeRaw(port->slave_fd_, port->path_);
    // The link appears at once, complete: made aside, then renamed over a stale one.
    const std::string aside = port->link_ + ".new" + std::to_string(getpid());
    unlink(aside.c_str());
    if (symlink(name, aside.c_str()) != 0 || rename(aside.c_str(), port->link_.c_str()) != 0) {
      const std::string why = Why();
      unlink(aside.c_str());
      throw InputError(port->link_ + ": cannot link the pseudo-terminal there (" + why + ")");
    }
    return port;
  }
  port->path_ = spec;
  port->fd_ = open(spec.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (port->fd_ < 0) throw InputError(spec + ": cannot open the serial device (" + Why() + ")");
  MakeRaw(port->fd_, spec);
  SetLineRate(port->fd_, baud, spec);
  tcflush(port->fd_, TCIOFLUSH);
  return port;
}

SerialPort::~SerialPort() {
  if (!link_.empty()) {
    // Removed only if it is still ours: another emulator may have taken the name since.
    char target[PATH_MAX];
    const ssize_t n = readlink(link_.c_str(), target, sizeof target - 1);
    if (n > 0 && path_ == std::string(target, static_cast<std::size_t>(n))) unlink(link_.c_str());
  }
  if (slave_fd_ >= 0) close(slave_fd_);
  if (fd_ >= 0) close(fd_);
}

std::string SerialPort::Read(std::chrono::milliseconds timeout) {
  pollfd p{fd_, POLLIN, 0};
  if (poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return "";
  // A device that went away (a USB adapter unplugged) hangs up; a pty cannot, as its
  // slave side is held open here.
  if (p.revents & (POLLHUP | POLLERR | POLLNVAL))
    throw InputError(path_ + ": the line hung up (device unplugged or gone)");
  if (!(p.revents & POLLIN)) return "";
  std::string bytes;
  char buffer[512];
  for (;;) {
    const ssize_t n = read(fd_, buffer, sizeof buffer);
    if (n < 0 && errno != EAGAIN && errno != EINTR)
      throw InputError(path_ + ": cannot read (" + Why() + ")");
    if (n <= 0) break;  // EAGAIN: all read
    bytes.append(buffer, static_cast<std::size_t>(n));
    if (bytes.size() >= 4096) break;
  }
  counters_.bytes_read += bytes.size();
  return bytes;
}

int SerialPort::Unread() const {
  int n = 0;
  if (slave_fd_ >= 0) {
    if (ioctl(slave_fd_, FIONREAD, &n) != 0) return 0;
  } else if (ioctl(fd_, TIOCOUTQ, &n) != 0) {
    return 0;
  }
  return n;
}

bool SerialPort::WritePending() {
  while (!pending_.empty()) {
    const ssize_t n = write(fd_, pending_.data(), pending_.size());
    if (n <= 0) return false;  // EAGAIN: the line is full for now
    pending_.erase(0, static_cast<std::size_t>(n));
  }
  return true;
}

void SerialPort::Flush() { WritePending(); }

bool SerialPort::WriteFrame(const std::string& frame, bool droppable) {
  const bool clear = WritePending();
  if (droppable && (!clear || Unread() > kMaxUnreadBytes)) {
    ++(clear ? counters_.dropped_unread : counters_.dropped_full);
    return false;
  }
  if (pending_.size() + frame.size() > kMaxPendingBytes) {
    ++counters_.dropped_full;
    return false;
  }
  const bool behind = !pending_.empty();
  pending_ += frame;
  if (!behind) {
    const std::size_t before = pending_.size();
    WritePending();
    if (!pending_.empty() && pending_.size() < before) ++counters_.partial_writes;
  }
  ++counters_.frames_written;
  return true;
}

void SerialPort::SetBaudRate(int baud) {
  if (slave_fd_ < 0) {
    // The frame before the change (its acknowledgement) goes out at the old rate.
    WritePending();
    tcdrain(fd_);
    SetLineRate(fd_, baud, path_);
  }
  baud_ = baud;
}

std::string SerialPort::Describe() const {
  if (slave_fd_ >= 0) return "pty " + link_ + " -> " + path_;
  return path_ + " at " + std::to_string(baud_) + " baud";
}

}  // namespace zenith::serial
