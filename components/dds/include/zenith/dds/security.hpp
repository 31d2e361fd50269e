// DDS Security for participants from ROS 2's environment variables, so a Zenith container
// joins a secured ROS 2 system as a ROS 2 node does:
//   ROS_SECURITY_ENABLE=true       turns it on (anything else: off)
//   ROS_SECURITY_KEYSTORE=DIR      a keystore in ROS 2's layout (zenith/security/keystore.hpp)
//   ROS_SECURITY_ENCLAVE=/fleet/robot1   the enclave (ROS_SECURITY_ENCLAVE_OVERRIDE wins)
//   ROS_SECURITY_STRATEGY=Enforce  a missing or broken enclave stops start-up; Permissive
//                                  (ROS 2's default) starts without security when the
//                                  enclave's files are missing, after saying so
// The builtin plugins of Cyclone DDS: PKI-DH authentication, permissions access control,
// AES-GCM-GMAC cryptography.
#pragma once

#include <dds/dds.h>

#include <optional>
#include <string>

namespace zenith::dds {

struct EnclaveFiles {
  std::string enclave;  // /fleet/robot1
  std::string directory;
};

// The enclave to secure participants with, or nullopt when security is off. Throws
// dds::Error naming the file and what is wrong when security is on and the enclave cannot
// be used (Enforce), or is broken rather than missing (either strategy).
std::optional<EnclaveFiles> SecurityFromEnvironment();

// Sets the DDS Security properties of a participant's QoS for the enclave.
void ApplySecurity(dds_qos_t* qos, const EnclaveFiles& files);

}  // namespace zenith::dds
