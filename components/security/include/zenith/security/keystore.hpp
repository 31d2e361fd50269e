// DDS Security keystores in ROS 2's layout (SROS2), so that a keystore made by
// `ros2 security` works with Zenith and one made here works with ROS 2 nodes:
//
//   KEYSTORE/public/ca.cert.pem               the CA (identity and permissions CA alike)
//           public/identity_ca.cert.pem     -> ca.cert.pem
//           public/permissions_ca.cert.pem  -> ca.cert.pem
//           private/ca.key.pem              (0600; the folder 0700)
//           private/identity_ca.key.pem     -> ca.key.pem
//           private/permissions_ca.key.pem  -> ca.key.pem
//           enclaves/governance.xml, governance.p7s (signed by the permissions CA)
//           enclaves/<enclave path>/cert.pem, key.pem (CN = the enclave path; OU: see
//               Handshake),
//               permissions.xml, permissions.p7s, and links to the two CA certificates
//               and the governance
//
// Keys are ECDSA on prime256v1 (DDS Security 9.3.1), certificates SHA-256, documents
// S/MIME signed (detached, text) as the builtin access-control plugin reads them.
#pragma once

#include <string>
#include <vector>

namespace zenith::security {

// What an enclave may do; its topics are DDS names (rt/<namespace>/...).
//   robot:      publishes its own namespace's topics; reads them (its commands) and the map
//   map_server: publishes the map and its own namespace's topics; reads every robot's
//               observations, camera_info and tf_static, and its own namespace
//   operator:   sends lifecycle commands and calibration requests to any robot; reads all
//   monitor:    reads everything, publishes nothing
// Every role publishes and reads ros_discovery_info (the ROS 2 graph).
enum class Role { kRobot, kMapServer, kOperator, kMonitor };
Role ParseRole(const std::string& name);  // throws InputError listing the roles
const char* ToString(Role role);

// Which side of the DDS Security authentication handshake an enclave's participant takes
// with others: the one whose GUID prefix (from the SHA-256 of its certificate's subject)
// is lower begins. Cyclone DDS 0.10 cannot answer a handshake that Fast DDS 2.9 begins
// (Fast DDS begins with DH+MODP-2048, whose public key Cyclone fails to parse:
// eclipse-cyclonedds/cyclonedds#701), so mixed pairs authenticate only when Cyclone
// begins. An OU in the subject picks the side:
//   kBegin   (Cyclone DDS participants: Zenith's own) the lowest 1/4096 of prefixes
//   kAnswer  (Fast DDS participants) the highest 1/4096
//   kAny     CN only, as `ros2 security` makes them
enum class Handshake { kBegin, kAnswer, kAny };
Handshake ParseHandshakeDds(const std::string& dds);  // cyclonedds | fastdds | any
const char* ToString(Handshake handshake);

struct EnclaveOptions {
  Role role = Role::kMonitor;
  // The namespace a robot or map server publishes in; empty: the enclave path's last
  // component (/fleet/robot1 -> robot1).
  std::string ros_namespace;
  int validity_days = 3650;
  Handshake handshake = Handshake::kBegin;
};

// Creates the keystore's CA and signed governance (authentication, access control and
// encryption on every topic of every domain). Throws InputError naming the path when it
// exists already as a keystore or cannot be written.
void CreateKeystore(const std::string& keystore);

// Creates an enclave: a key, a certificate from the keystore's CA, and permissions for
// the role, signed by the permissions CA. Throws InputError for an invalid enclave path
// (ROS 2's rules: /name/name..., letters, digits and _), a keystore that is not one, or an
// enclave that exists already.
void CreateEnclave(const std::string& keystore, const std::string& enclave,
                   const EnclaveOptions& options);

struct EnclaveInfo {
  std::string path;                   // /fleet/robot1
  std::string subject;                // of cert.pem: OU=dds handshake 1234,CN=/fleet/robot1
  std::string not_after;              // of cert.pem, ISO 8601 UTC
  std::string guid_prefix;            // its participants' GUID prefix, first 6 bytes (hex)
  std::string role;                   // from permissions.xml's comment, "" when not made by Zenith
  std::vector<std::string> problems;  // files missing, certificate or signature not valid
};
// Every enclave of the keystore (each folder with a key.pem), checked.
std::vector<EnclaveInfo> ListEnclaves(const std::string& keystore);
// One enclave folder, checked on its own files (as deployed on a robot): every file there,
// the certificate from the identity CA, not expired, the key the certificate's, and the
// governance and permissions signed by the permissions CA.
EnclaveInfo CheckEnclave(const std::string& enclave_dir);

// The permissions document of an enclave for a role (exposed for tests and `zenith
// security`): DDS Security 1.1 permissions XML.
// subject: the certificate's, RFC 2253 (the grant's subject_name).
std::string PermissionsXml(const std::string& enclave, const std::string& subject,
                           const EnclaveOptions& options, const std::string& not_before,
                           const std::string& not_after);
std::string GovernanceXml();

}  // namespace zenith::security
