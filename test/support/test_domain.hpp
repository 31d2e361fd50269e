// A DDS domain for one test process, no other test's: leased by an exclusive lock on
// /tmp/zenith-test-domains/<domain>.lock, held until the process exits (lib.sh and
// stargazer_test.py lease from the same files). Test processes run in parallel; domains
// picked by PID alone collided.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <stdexcept>
#include <string>

namespace zenith::test {

// Cyclone maps domain d to ports 7400 + 250 d: domains 1 to 229 fit in 16 bits.
constexpr int kFirstTestDomain = 1, kLastTestDomain = 229;

// A domain no other running test holds; each call leases another.
inline int LeaseTestDomain() {
  const std::string folder = "/tmp/zenith-test-domains";
  ::mkdir(folder.c_str(), 0777);
  const int span = kLastTestDomain - kFirstTestDomain + 1;
  const int start = static_cast<int>(::getpid() % span);
  for (int i = 0; i < span; ++i) {
    const int domain = kFirstTestDomain + (start + i) % span;
    const std::string path = folder + "/" + std::to_string(domain) + ".lock";
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return domain;  // fd stays open: the lease
    ::close(fd);
  }
  throw std::runtime_error("no free test domain in " + folder);
}

}  // namespace zenith::test
