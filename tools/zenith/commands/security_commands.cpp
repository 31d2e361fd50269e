// zenith security create-keystore | create-enclave | list: DDS Security keystores in
// ROS 2's layout (zenith/security/keystore.hpp does the work).
#include <cstdio>

#include "commands.hpp"
#include "json.hpp"
#include "zenith/io/error.hpp"
#include "zenith/security/keystore.hpp"

namespace zenith::cli {
namespace {

int RunCreateKeystore(const ParsedArgs& args) {
  const std::string keystore = args.positionals().at(0);
  security::CreateKeystore(keystore);
  std::printf(
      "keystore %s: CA, governance signed; add enclaves with `zenith security "
      "create-enclave %s /fleet/robot1 --role robot`\n",
      keystore.c_str(), keystore.c_str());
  return 0;
}

int RunCreateEnclave(const ParsedArgs& args) {
  if (args.positionals().size() != 2)
    throw UsageError("expected KEYSTORE and an enclave path, e.g. /fleet/robot1");
  security::EnclaveOptions options;
  options.role = security::ParseRole(args.Get("role"));
  options.ros_namespace = args.GetOr("namespace", "");
  options.validity_days = static_cast<int>(args.GetInt("validity-days", 3650));
  options.handshake = security::ParseHandshakeDds(args.GetOr("dds", "cyclonedds"));
  const std::string& keystore = args.positionals()[0];
  const std::string& enclave = args.positionals()[1];
  security::CreateEnclave(keystore, enclave, options);
  std::printf("enclave %s (%s; %s) in %s\n", enclave.c_str(), security::ToString(options.role),
              security::ToString(options.handshake), keystore.c_str());
  return 0;
}

int RunList(const ParsedArgs& args) {
  int problems = 0;
  for (const auto& e : security::ListEnclaves(args.positionals().at(0))) {
    std::printf("%s\n", json::Line({{"enclave", e.path},
                                    {"role", e.role},
                                    {"subject", e.subject},
                                    {"not_after", e.not_after},
                                    {"guid_prefix", e.guid_prefix},
                                    {"problems", e.problems}})
                            .c_str());
    problems += static_cast<int>(e.problems.size());
  }
  return problems > 0 ? 1 : 0;
}

}  // namespace

std::vector<CommandSpec> SecurityCommands() {
  return {
      {"security create-keystore",
       "make a DDS Security keystore (ROS 2's SROS2 layout)",
       "KEYSTORE",
       true,
       {},
       "A CA (ECDSA prime256v1) for identities and permissions, and the governance (every\n"
       "topic authenticated, access-controlled and encrypted) signed by it. ROS 2 nodes use\n"
       "it as they use one made by `ros2 security create_keystore`.",
       RunCreateKeystore},
      {"security create-enclave",
       "add an enclave: key, certificate and permissions for a role",
       "KEYSTORE ENCLAVE",
       true,
       {{"role", "ROLE", "robot, map_server, operator or monitor (required)"},
        {"namespace", "NS", "the namespace it publishes in (default: the enclave's last name)"},
        {"validity-days", "N", "certificate and permissions valid for N days (default 3650)"},
        {"dds", "DDS",
         "cyclonedds (default: Zenith, ROS 2 on rmw_cyclonedds), fastdds (a ROS 2 node on "
         "rmw_fastrtps) or any"}},
       "robot: publishes rt/<ns>/*, reads rt/<ns>/* and the map. map_server: publishes the\n"
       "map and rt/<ns>/*, reads observations, camera_info and tf_static of every robot.\n"
       "operator: sends lifecycle commands and calibration requests, reads everything\n"
       "(a web monitor with --allow-commands). monitor: reads everything (a web monitor).\n"
       "Both publish rt/<ns>/* for a container of their own (zenith monitor --web).\n"
       "All: ros_discovery_info, and rt/diagnostics for their containers' reports.\n"
       "--dds: Cyclone DDS 0.10 cannot answer a handshake begun by Fast DDS 2.9\n"
       "(eclipse-cyclonedds/cyclonedds#701); the lower GUID begins, and the GUID comes from\n"
       "the certificate's subject, so an OU in it puts cyclonedds enclaves first and\n"
       "fastdds ones last.",
       RunCreateEnclave},
      {"security list",
       "the keystore's enclaves, each checked",
       "KEYSTORE",
       true,
       {},
       "One JSON line per enclave: path, role, certificate subject and expiry, the GUID\n"
       "prefix its participants take (the lower of two begins the handshake), and the\n"
       "problems found (missing files, a certificate not from the identity CA, a signature\n"
       "not from the permissions CA). Exits 1 when there is a problem.",
       RunList},
  };
}

}  // namespace zenith::cli
