// zenith_container LAUNCH.yaml: hosts the components a launch file lists (see
// zenith/runtime/container.hpp) until SIGINT or SIGTERM, then stops them cleanly.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>

#include "zenith/runtime/container.hpp"

namespace {

std::atomic<bool> g_stop{false};

extern "C" void OnSignal(int) { g_stop = true; }

std::vector<std::string> LibraryDirs() {
  std::vector<std::string> dirs;
  if (const char* path = std::getenv("ZENITH_COMPONENT_PATH")) {
    std::stringstream in(path);
    std::string dir;
    while (std::getline(in, dir, ':'))
      if (!dir.empty()) dirs.push_back(dir);
  }
  char exe[4096];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {
    std::string self(exe, static_cast<std::size_t>(n));
    const std::string dir = self.substr(0, self.find_last_of('/'));
    dirs.push_back(dir + "/../lib");  // installed: bin/ next to lib/
  }
  dirs.push_back(ZENITH_COMPONENT_BUILD_DIR);  // the build tree
  return dirs;
}

int Usage() {
  std::cerr << "usage: zenith_container LAUNCH.yaml\n"
               "       zenith_container --list [LIBRARY...]   registered components and their "
               "parameters\n"
               "Runs the components the launch file lists until SIGINT or SIGTERM.\n"
               "Component libraries are looked up in $ZENITH_COMPONENT_PATH, ../lib and the "
               "build tree.\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace zenith::runtime;
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) return Usage();
  try {
    if (!std::strcmp(argv[1], "--list")) {
      std::vector<std::string> libraries(argv + 2, argv + argc);
      if (libraries.empty()) libraries.push_back("zenith_components");
      for (const auto& l : libraries) LoadComponentLibrary(l, LibraryDirs());
      for (const auto& type : Registry::Instance().TypeNames()) {
        const auto component = Registry::Instance().Create(type, "example");
        std::cout << type << "\n";
        std::istringstream lines(component->parameters().Describe());
        for (std::string line; std::getline(lines, line);) std::cout << "  " << line << "\n";
      }
      return 0;
    }
    if (argc != 2) return Usage();
    struct sigaction action {};
    action.sa_handler = OnSignal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);

    Container container(LoadLaunchFile(argv[1]), LibraryDirs());
    container.Load();
    const auto failures = container.Start();
    for (const auto& f : failures) std::cerr << "zenith_container: " << f << "\n";
    std::string names;
    for (const auto* c : container.components())
      names += (names.empty() ? "" : ", ") + c->name() + " (" + ToString(c->state()) + ")";
    std::cerr << "zenith_container " << container.launch().name << ": " << names << "; domain "
              << container.launch().domain_id << ", namespace '" << container.launch().ros_namespace
              << "'\n";
    container.Spin(g_stop);
    container.Stop();
    std::cerr << "zenith_container " << container.launch().name << ": stopped\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "zenith_container: " << e.what() << "\n";
    return 1;
  }
}
