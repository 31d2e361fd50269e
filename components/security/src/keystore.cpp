#include "zenith/security/keystore.hpp"

#include <openssl/bio.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>

#include <array>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <regex>

#include "zenith/io/error.hpp"
#include "zenith/io/files.hpp"

namespace zenith::security {

namespace fs = std::filesystem;

namespace {

template <typename T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Name = std::unique_ptr<X509_NAME, Deleter<X509_NAME, X509_NAME_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtx = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;

// The oldest error OpenSSL queued, as text (the queue is emptied).
std::string OpenSslError() {
  const unsigned long code = ERR_get_error();
  ERR_clear_error();
  if (code == 0) return "no OpenSSL error";
  char text[256];
  ERR_error_string_n(code, text, sizeof text);
  return text;
}
[[noreturn]] void Fail(const std::string& what, const std::string& why) {
  throw InputError(what + ": " + why);
}

Bio MemoryBio() { return Bio(BIO_new(BIO_s_mem())); }
std::string Contents(BIO* bio) {
  char* data = nullptr;
  const long size = BIO_get_mem_data(bio, &data);
  return std::string(data, static_cast<std::size_t>(size));
}

Key MakeKey() {
  Key key(EVP_EC_gen("prime256v1"));
  if (!key) Fail("key generation (prime256v1)", OpenSslError());
  return key;
}

Name CommonName(const std::string& common_name) {
  Name name(X509_NAME_new());
  X509_NAME_add_entry_by_txt(name.get(), "CN", MBSTRING_UTF8,
                             reinterpret_cast<const unsigned char*>(common_name.c_str()), -1, -1,
                             0);
  return name;
}

// The first six bytes of the GUID prefix a participant with this subject takes (DDS
// Security 1.1, 9.3.3: a set bit, then the SHA-256 of the subject's DER shifted by one
// bit). Of two participants, the one with the lower prefix begins the handshake.
std::array<unsigned char, 6> AdjustedGuidStart(X509_NAME* subject) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (X509_NAME_digest(subject, EVP_sha256(), md, &length) != 1 || length < 6)
    Fail("subject name", "cannot hash it (" + OpenSslError() + ")");
  std::array<unsigned char, 6> prefix{};
  prefix[0] = static_cast<unsigned char>(0x80 | (md[0] >> 1));
  for (int i = 1; i < 6; ++i)
    prefix[i] = static_cast<unsigned char>((md[i - 1] << 7) | (md[i] >> 1));
  return prefix;
}

// CN = the enclave path, and for Handshake::kBegin / kAnswer an OU chosen so that the
// participant's GUID prefix is among the lowest / highest 1/4096 of all (see
// EnclaveOptions::handshake).
Name EnclaveSubject(const std::string& enclave, Handshake handshake) {
  if (handshake == Handshake::kAny) return CommonName(enclave);
  for (int n = 0; n < 1000000; ++n) {
    Name name = CommonName(enclave);
    const std::string unit = "dds handshake " + std::to_string(n);
    X509_NAME_add_entry_by_txt(name.get(), "OU", MBSTRING_UTF8,
                               reinterpret_cast<const unsigned char*>(unit.c_str()), -1, -1, 0);
    const auto prefix = AdjustedGuidStart(name.get());
    if (handshake == Handshake::kBegin ? prefix[0] == 0x80 && prefix[1] < 0x08
                                       : prefix[0] == 0xff && prefix[1] >= 0xf8)
      return name;
  }
  Fail("subject for " + enclave, "no name found for the handshake side asked for");
}

// A certificate for `subject`, signed by the issuer (self-signed without one).
Cert MakeCert(X509_NAME* subject, EVP_PKEY* key, X509* issuer, EVP_PKEY* issuer_key, bool ca,
              int validity_days) {
  Cert cert(X509_new());
  X509_set_version(cert.get(), 2);  // v3
  std::unique_ptr<BIGNUM, Deleter<BIGNUM, BN_free>> serial(BN_new());
  BN_rand(serial.get(), 64, BN_RAND_TOP_ANY, BN_RAND_BOTTOM_ANY);
  BN_to_ASN1_INTEGER(serial.get(), X509_get_serialNumber(cert.get()));
  X509_gmtime_adj(X509_getm_notBefore(cert.get()), -24L * 3600);  // clocks a day behind
  X509_gmtime_adj(X509_getm_notAfter(cert.get()), 24L * 3600 * validity_days);
  X509_set_pubkey(cert.get(), key);
  X509_set_subject_name(cert.get(), subject);
  X509_set_issuer_name(cert.get(),
                       issuer ? X509_get_subject_name(issuer) : X509_get_subject_name(cert.get()));
  X509V3_CTX context;
  X509V3_set_ctx(&context, issuer ? issuer : cert.get(), cert.get(), nullptr, nullptr, 0);
  X509_EXTENSION* constraints = X509V3_EXT_conf_nid(nullptr, &context, NID_basic_constraints,
                                                    ca ? "critical,CA:TRUE,pathlen:1" : "CA:FALSE");
  if (!constraints) Fail("certificate", OpenSslError());
  X509_add_ext(cert.get(), constraints, -1);
  X509_EXTENSION_free(constraints);
  if (X509_sign(cert.get(), issuer_key ? issuer_key : key, EVP_sha256()) == 0)
    Fail("certificate", OpenSslError());
  return cert;
}

std::string Pem(X509* cert) {
  Bio bio = MemoryBio();
  PEM_write_bio_X509(bio.get(), cert);
  return Contents(bio.get());
}
std::string Pem(EVP_PKEY* key) {  // PKCS#8, unencrypted: the plugins read it without a password
  Bio bio = MemoryBio();
  PEM_write_bio_PrivateKey(bio.get(), key, nullptr, nullptr, 0, nullptr, nullptr);
  return Contents(bio.get());
}

Cert LoadCert(const std::string& path) {
  const std::string pem = ReadFile(path);
  Bio bio(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())));
  Cert cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) Fail(path, "not a PEM certificate (" + OpenSslError() + ")");
  return cert;
}
Key LoadKey(const std::string& path) {
  const std::string pem = ReadFile(path);
  Bio bio(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())));
  Key key(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
  if (!key) Fail(path, "not a PEM private key without a password (" + OpenSslError() + ")");
  return key;
}

// S/MIME, detached signature over the text, as `openssl smime -sign -text` writes it.
std::string SignSmime(X509* cert, EVP_PKEY* key, const std::string& document) {
  constexpr int kFlags = PKCS7_DETACHED | PKCS7_TEXT;
  Bio in(BIO_new_mem_buf(document.data(), static_cast<int>(document.size())));
  Pkcs7 signature(PKCS7_sign(cert, key, nullptr, in.get(), kFlags));
  if (!signature) Fail("signing", OpenSslError());
  Bio again(BIO_new_mem_buf(document.data(), static_cast<int>(document.size())));
  Bio out = MemoryBio();
  if (SMIME_write_PKCS7(out.get(), signature.get(), again.get(), kFlags) == 0)
    Fail("signing", OpenSslError());
  return Contents(out.get());
}

// Whether `signed_path` is S/MIME signed by `ca`; the reason when not.
std::string SmimeProblem(const std::string& signed_path, X509* ca) {
  const std::string text = ReadFile(signed_path);
  Bio in(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  BIO* content = nullptr;
  Pkcs7 signature(SMIME_read_PKCS7(in.get(), &content));
  Bio content_owner(content);
  if (!signature) return signed_path + ": not S/MIME (" + OpenSslError() + ")";
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  Bio out = MemoryBio();
  if (PKCS7_verify(signature.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1)
    return signed_path + ": signature not valid for the permissions CA (" + OpenSslError() + ")";
  return "";
}

// Whether `cert` comes from `ca`; the reason when not.
std::string ChainProblem(const std::string& cert_path, X509* cert, X509* ca) {
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  StoreCtx context(X509_STORE_CTX_new());
  X509_STORE_CTX_init(context.get(), store.get(), cert, nullptr);
  if (X509_verify_cert(context.get()) == 1) return "";
  return cert_path + ": " + X509_verify_cert_error_string(X509_STORE_CTX_get_error(context.get())) +
         " (against the identity CA)";
}

std::string Iso8601(std::time_t t) {
  char text[32];
  std::tm utc{};
  gmtime_r(&t, &utc);
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  return text;
}
std::string TimeText(const ASN1_TIME* t) {
  std::tm utc{};
  if (ASN1_TIME_to_tm(t, &utc) != 1) return "?";
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}
std::string Subject(X509* cert) {
  Bio bio = MemoryBio();
  X509_NAME_print_ex(bio.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253);
  return Contents(bio.get());
}

void MakeFolder(const fs::path& path, fs::perms perms) {
  std::error_code error;
  fs::create_directories(path, error);
  if (error) Fail(path.string(), "cannot create the folder (" + error.message() + ")");
  fs::permissions(path, perms, error);
}
// A relative symbolic link, as SROS2 makes them (the keystore can move).
void Link(const fs::path& target, const fs::path& link) {
  std::error_code error;
  fs::remove(link, error);
  fs::create_symlink(fs::relative(target, link.parent_path()), link, error);
  if (error)
    Fail(link.string(), "cannot link to " + target.string() + " (" + error.message() + ")");
}

bool IsKeystore(const fs::path& keystore) {
  for (const char* file :
       {"public/identity_ca.cert.pem", "public/permissions_ca.cert.pem",
        "private/identity_ca.key.pem", "private/permissions_ca.key.pem", "enclaves/governance.p7s"})
    if (!fs::is_regular_file(keystore / file)) return false;
  return true;
}

std::string LastComponent(const std::string& enclave) {
  return enclave.substr(enclave.rfind('/') + 1);
}

}  // namespace

Role ParseRole(const std::string& name) {
  if (name == "robot") return Role::kRobot;
  if (name == "map_server") return Role::kMapServer;
  if (name == "operator") return Role::kOperator;
  if (name == "monitor") return Role::kMonitor;
  throw InputError("role '" + name + "' (expected robot, map_server, operator or monitor)");
}

Handshake ParseHandshakeDds(const std::string& dds) {
  if (dds == "cyclonedds") return Handshake::kBegin;
  if (dds == "fastdds") return Handshake::kAnswer;
  if (dds == "any") return Handshake::kAny;
  throw InputError("dds '" + dds + "' (expected cyclonedds, fastdds or any)");
}

const char* ToString(Handshake handshake) {
  switch (handshake) {
    case Handshake::kBegin:
      return "begins the handshake";
    case Handshake::kAnswer:
      return "answers the handshake";
    case Handshake::kAny:
      return "either side of the handshake";
  }
  return "?";
}

const char* ToString(Role role) {
  switch (role) {
    case Role::kRobot:
      return "robot";
    case Role::kMapServer:
      return "map_server";
    case Role::kOperator:
      return "operator";
    case Role::kMonitor:
      return "monitor";
  }
  return "?";
}

std::string GovernanceXml() {
  // Authentication, access control and encryption everywhere; no unauthenticated peers.
  return R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";
}

std::string PermissionsXml(const std::string& enclave, const std::string& subject,
                           const EnclaveOptions& options, const std::string& not_before,
                           const std::string& not_after) {
  const std::string ns =
      options.ros_namespace.empty() ? LastComponent(enclave) : options.ros_namespace;
  std::vector<std::string> publish = {"ros_discovery_info"}, subscribe = {"ros_discovery_info"};
  switch (options.role) {
    case Role::kRobot:
      // rt/diagnostics: every container's components' reports, where ROS 2 looks.
      publish.insert(publish.end(), {"rt/" + ns + "/*", "rt/diagnostics"});
      subscribe.insert(subscribe.end(), {"rt/" + ns + "/*", "rt/zenith/landmark_map"});
      break;
    case Role::kMapServer:
      publish.insert(publish.end(),
                     {"rt/zenith/landmark_map", "rt/" + ns + "/*", "rt/diagnostics"});
      subscribe.insert(subscribe.end(), {"rt/*/zenith/observations", "rt/*/camera/camera_info",
                                         "rt/*/tf_static", "rt/" + ns + "/*"});
      break;
    // Both may run a container of their own in their namespace (a web monitor's), with
    // its reports on rt/diagnostics.
    case Role::kOperator:
      publish.insert(publish.end(), {"rt/*/zenith/lifecycle", "rt/*/zenith/calibration_request",
                                     "rt/" + ns + "/*", "rt/diagnostics"});
      subscribe.push_back("rt/*");
      break;
    case Role::kMonitor:
      publish.insert(publish.end(), {"rt/" + ns + "/*", "rt/diagnostics"});
      subscribe.push_back("rt/*");
      break;
  }
  auto topics = [](const std::vector<std::string>& list) {
    std::string xml;
    for (const auto& t : list) xml += "            <topic>" + t + "</topic>\n";
    return xml;
  };
  std::string xml = R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
)";
  xml += "  <!-- zenith role: " + std::string(ToString(options.role)) + ", namespace: " + ns +
         " -->\n";
  xml += "  <permissions>\n    <grant name=\"" + enclave + "\">\n      <subject_name>" + subject +
         "</subject_name>\n      <validity>\n        <not_before>" + not_before +
         "</not_before>\n        <not_after>" + not_after +
         "</not_after>\n      </validity>\n      <allow_rule>\n"
         "        <domains><id_range><min>0</min><max>230</max></id_range></domains>\n";
  xml += "        <publish>\n          <topics>\n" +
         topics(publish) +  // ros_discovery_info at least
         "          </topics>\n        </publish>\n";
  xml += "        <subscribe>\n          <topics>\n" + topics(subscribe) +
         "          </topics>\n        </subscribe>\n";
  xml +=
      "      </allow_rule>\n      <default>DENY</default>\n    </grant>\n  </permissions>\n"
      "</dds>\n";
  return xml;
}

void CreateKeystore(const std::string& keystore_path) {
  const fs::path keystore(keystore_path);
  if (IsKeystore(keystore)) Fail(keystore_path, "a keystore exists there already");
  MakeFolder(keystore / "public", fs::perms::owner_all | fs::perms::group_read |
                                      fs::perms::group_exec | fs::perms::others_read |
                                      fs::perms::others_exec);
  MakeFolder(keystore / "private", fs::perms::owner_all);
  MakeFolder(keystore / "enclaves", fs::perms::owner_all | fs::perms::group_read |
                                        fs::perms::group_exec | fs::perms::others_read |
                                        fs::perms::others_exec);
  Key key = MakeKey();
  Cert ca =
      MakeCert(CommonName("zenith_keystore_ca").get(), key.get(), nullptr, nullptr, true, 3650);
  WriteFileAtomic((keystore / "private/ca.key.pem").string(), Pem(key.get()), 0600);
  WriteFileAtomic((keystore / "public/ca.cert.pem").string(), Pem(ca.get()));
  for (const char* name : {"identity_ca", "permissions_ca"}) {
    Link(keystore / "public/ca.cert.pem", keystore / "public" / (std::string(name) + ".cert.pem"));
    Link(keystore / "private/ca.key.pem", keystore / "private" / (std::string(name) + ".key.pem"));
  }
  const std::string governance = GovernanceXml();
  WriteFileAtomic((keystore / "enclaves/governance.xml").string(), governance);
  WriteFileAtomic((keystore / "enclaves/governance.p7s").string(),
                  SignSmime(ca.get(), key.get(), governance));
}

void CreateEnclave(const std::string& keystore_path, const std::string& enclave,
                   const EnclaveOptions& options) {
  static const std::regex kEnclavePath("(/[A-Za-z_][A-Za-z0-9_]*)+");
  if (!std::regex_match(enclave, kEnclavePath))
    Fail("enclave '" + enclave + "'",
         "expected a path like /fleet/robot1 (components of letters, digits and _, not "
         "starting with a digit)");
  if (options.validity_days < 1 || options.validity_days > 36500)
    Fail("validity " + std::to_string(options.validity_days) + " days", "expected 1 to 36500");
  const fs::path keystore(keystore_path);
  if (!IsKeystore(keystore))
    Fail(keystore_path,
         "not a keystore (expected public/, private/ and enclaves/governance.p7s; "
         "make one with `zenith security create-keystore`)");
  const fs::path dir = keystore / "enclaves" / enclave.substr(1);
  if (fs::exists(dir / "key.pem")) Fail(dir.string(), "the enclave exists already");
  MakeFolder(dir, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec);

  Cert identity_ca = LoadCert((keystore / "public/identity_ca.cert.pem").string());
  Key identity_key = LoadKey((keystore / "private/identity_ca.key.pem").string());
  Key key = MakeKey();
  Cert cert = MakeCert(EnclaveSubject(enclave, options.handshake).get(), key.get(),
                       identity_ca.get(), identity_key.get(), false, options.validity_days);
  WriteFileAtomic((dir / "key.pem").string(), Pem(key.get()), 0600);
  WriteFileAtomic((dir / "cert.pem").string(), Pem(cert.get()));
  for (const char* name : {"identity_ca.cert.pem", "permissions_ca.cert.pem"})
    Link(keystore / "public" / name, dir / name);
  Link(keystore / "enclaves/governance.p7s", dir / "governance.p7s");

  const std::time_t now = std::time(nullptr);
  const std::string permissions =
      PermissionsXml(enclave, Subject(cert.get()), options, Iso8601(now - 24 * 3600),
                     Iso8601(now + std::time_t{24 * 3600} * options.validity_days));
  Cert permissions_ca = LoadCert((keystore / "public/permissions_ca.cert.pem").string());
  Key permissions_key = LoadKey((keystore / "private/permissions_ca.key.pem").string());
  WriteFileAtomic((dir / "permissions.xml").string(), permissions);
  WriteFileAtomic((dir / "permissions.p7s").string(),
                  SignSmime(permissions_ca.get(), permissions_key.get(), permissions));
}

EnclaveInfo CheckEnclave(const std::string& enclave_dir) {
  const fs::path dir(enclave_dir);
  EnclaveInfo info;
  for (const char* file : {"cert.pem", "key.pem", "identity_ca.cert.pem", "permissions_ca.cert.pem",
                           "governance.p7s", "permissions.p7s"})
    if (!fs::is_regular_file(dir / file))
      info.problems.push_back((dir / file).string() + ": missing (or a broken link)");
  if (!info.problems.empty()) return info;
  try {
    const std::string cert_path = (dir / "cert.pem").string();
    Cert cert = LoadCert(cert_path);
    Key key = LoadKey((dir / "key.pem").string());
    Cert identity_ca = LoadCert((dir / "identity_ca.cert.pem").string());
    Cert permissions_ca = LoadCert((dir / "permissions_ca.cert.pem").string());
    info.subject = Subject(cert.get());
    char hex[4];
    for (unsigned char byte : AdjustedGuidStart(X509_get_subject_name(cert.get()))) {
      std::snprintf(hex, sizeof hex, "%02x", byte);
      info.guid_prefix += hex;
    }
    info.not_after = TimeText(X509_get0_notAfter(cert.get()));
    if (X509_cmp_current_time(X509_get0_notAfter(cert.get())) < 0)
      info.problems.push_back(cert_path + ": expired on " + info.not_after);
    if (X509_check_private_key(cert.get(), key.get()) != 1) {
      ERR_clear_error();
      info.problems.push_back((dir / "key.pem").string() + ": not the key of " + cert_path);
    }
    if (auto why = ChainProblem(cert_path, cert.get(), identity_ca.get()); !why.empty())
      info.problems.push_back(why);
    for (const char* file : {"governance.p7s", "permissions.p7s"})
      if (auto why = SmimeProblem((dir / file).string(), permissions_ca.get()); !why.empty())
        info.problems.push_back(why);
    if (fs::is_regular_file(dir / "permissions.xml")) {
      static const std::regex kRole("<!-- zenith role: (\\w+),");
      std::smatch m;
      const std::string xml = ReadFile((dir / "permissions.xml").string());
      if (std::regex_search(xml, m, kRole)) info.role = m[1];
    }
  } catch (const InputError& e) {
    info.problems.push_back(e.what());
  }
  return info;
}

std::vector<EnclaveInfo> ListEnclaves(const std::string& keystore_path) {
  const fs::path keystore(keystore_path);
  if (!IsKeystore(keystore)) Fail(keystore_path, "not a keystore");
  const fs::path enclaves = keystore / "enclaves";
  std::vector<EnclaveInfo> out;
  for (const auto& entry : fs::recursive_directory_iterator(enclaves)) {
    if (entry.path().filename() != "key.pem") continue;
    EnclaveInfo info = CheckEnclave(entry.path().parent_path().string());
    info.path = "/" + fs::relative(entry.path().parent_path(), enclaves).generic_string();
    out.push_back(std::move(info));
  }
  std::sort(out.begin(), out.end(),
            [](const EnclaveInfo& a, const EnclaveInfo& b) { return a.path < b.path; });
  return out;
}

}  // namespace zenith::security
