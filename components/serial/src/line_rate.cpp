// Kept apart: Linux's termios2 (any rate, 14400 included, which <termios.h> has no
// constant for) comes from <asm/termbits.h>, which cannot share a file with <termios.h>.
#include <asm/termbits.h>
#include <sys/ioctl.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "zenith/io/error.hpp"
#include "zenith/serial/serial_port.hpp"

namespace zenith::serial {

void SetLineRate(int fd, int baud, const std::string& path) {
  struct termios2 tio {};
  if (ioctl(fd, TCGETS2, &tio) != 0)
    throw InputError(path + ": cannot read the line settings (" + std::strerror(errno) + ")");
  tio.c_cflag &= ~static_cast<tcflag_t>(CBAUD | (CBAUD << IBSHIFT));
  tio.c_cflag |= BOTHER | (BOTHER << IBSHIFT);
  tio.c_ispeed = static_cast<speed_t>(baud);
  tio.c_ospeed = static_cast<speed_t>(baud);
  if (ioctl(fd, TCSETS2, &tio) != 0)
    throw InputError(path + ": cannot set " + std::to_string(baud) + " baud (" +
                     std::strerror(errno) + ")");
}

}  // namespace zenith::serial
