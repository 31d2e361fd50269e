#include "zenith/dds/security.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "zenith/dds/dds.hpp"
#include "zenith/security/keystore.hpp"

namespace zenith::dds {

namespace {

std::string Env(const char* name) {
  const char* value = std::getenv(name);
  return value ? value : "";
}

}  // namespace

std::optional<EnclaveFiles> SecurityFromEnvironment() {
  if (Env("ROS_SECURITY_ENABLE") != "true") return std::nullopt;
  const std::string strategy =
      Env("ROS_SECURITY_STRATEGY").empty() ? "Permissive" : Env("ROS_SECURITY_STRATEGY");
  if (strategy != "Enforce" && strategy != "Permissive")
    throw Error(DDS_RETCODE_NOT_ALLOWED_BY_SECURITY,
                "ROS_SECURITY_STRATEGY: '" + strategy + "' (expected Enforce or Permissive)");
  const bool enforce = strategy == "Enforce";
  const std::string keystore = Env("ROS_SECURITY_KEYSTORE");
  std::string enclave = Env("ROS_SECURITY_ENCLAVE_OVERRIDE");
  if (enclave.empty()) enclave = Env("ROS_SECURITY_ENCLAVE");
  if (enclave.empty()) enclave = "/";
  if (keystore.empty()) {
    if (!enforce) {
      std::fprintf(stderr,
                   "security: ROS_SECURITY_KEYSTORE not set: starting WITHOUT security "
                   "(ROS_SECURITY_STRATEGY=Permissive)\n");
      return std::nullopt;
    }
    throw Error(DDS_RETCODE_NOT_ALLOWED_BY_SECURITY,
                "ROS_SECURITY_KEYSTORE: not set (ROS_SECURITY_ENABLE=true, Enforce)");
  }
  EnclaveFiles files;
  files.enclave = enclave;
  files.directory = (std::filesystem::path(keystore) / "enclaves" /
                     (enclave == "/" ? std::string() : enclave.substr(1)))
                        .lexically_normal()
                        .string();
  const security::EnclaveInfo check = security::CheckEnclave(files.directory);
  if (check.problems.empty()) return files;
  const bool missing = !std::filesystem::is_directory(files.directory);
  if (missing && !enforce) {
    std::fprintf(stderr,
                 "security: no enclave %s in %s: starting WITHOUT security "
                 "(ROS_SECURITY_STRATEGY=Permissive)\n",
                 enclave.c_str(), keystore.c_str());
    return std::nullopt;
  }
  std::string problems;
  for (const auto& p : check.problems) problems += (problems.empty() ? "" : "; ") + p;
  throw Error(DDS_RETCODE_NOT_ALLOWED_BY_SECURITY, "security enclave " + enclave + ": " + problems);
}

void ApplySecurity(dds_qos_t* qos, const EnclaveFiles& files) {
  const auto file = [&](const char* name) { return "file:" + files.directory + "/" + name; };
  const std::string plugins = ZENITH_DDS_SECURITY_PLUGIN_DIR;
  const struct {
    const char* name;
    std::string value;
  } properties[] = {
      {"dds.sec.auth.library.path", plugins + "/libdds_security_auth.so"},
      {"dds.sec.auth.library.init", "init_authentication"},
      {"dds.sec.auth.library.finalize", "finalize_authentication"},
      {"dds.sec.auth.identity_ca", file("identity_ca.cert.pem")},
      {"dds.sec.auth.identity_certificate", file("cert.pem")},
      {"dds.sec.auth.private_key", file("key.pem")},
      {"dds.sec.access.library.path", plugins + "/libdds_security_ac.so"},
      {"dds.sec.access.library.init", "init_access_control"},
      {"dds.sec.access.library.finalize", "finalize_access_control"},
      {"dds.sec.access.permissions_ca", file("permissions_ca.cert.pem")},
      {"dds.sec.access.governance", file("governance.p7s")},
      {"dds.sec.access.permissions", file("permissions.p7s")},
      {"dds.sec.crypto.library.path", plugins + "/libdds_security_crypto.so"},
      {"dds.sec.crypto.library.init", "init_crypto"},
      {"dds.sec.crypto.library.finalize", "finalize_crypto"},
  };
  for (const auto& p : properties) dds_qset_prop(qos, p.name, p.value.c_str());
}

}  // namespace zenith::dds
