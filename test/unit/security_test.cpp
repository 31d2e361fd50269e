// DDS Security keystores: the SROS2 layout, certificates and signatures that OpenSSL's own
// command line accepts, and the checks of `zenith security list` on broken ones.
#include <gtest/gtest.h>
#include <openssl/pem.h>
#include <openssl/sha.h>
#include <openssl/x509.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <utility>

#include "zenith/io/error.hpp"
#include "zenith/io/files.hpp"
#include "zenith/security/keystore.hpp"

namespace zenith::security {
namespace {

namespace fs = std::filesystem;

class Keystore : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("keystore_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    CreateKeystore(dir_.string());
  }
  void TearDown() override { fs::remove_all(dir_); }
  // Runs the openssl command line; true when it succeeds.
  static bool OpenSsl(const std::string& arguments) {
    return std::system(("openssl " + arguments + " >/dev/null 2>&1").c_str()) == 0;
  }
  fs::path dir_;
};

TEST_F(Keystore, HasRos2sLayoutAndOpenSslAcceptsIt) {
  EnclaveOptions robot;
  robot.role = Role::kRobot;
  CreateEnclave(dir_.string(), "/fleet/robot1", robot);
  const fs::path e = dir_ / "enclaves/fleet/robot1";
  for (const char* file :
       {"public/ca.cert.pem", "public/identity_ca.cert.pem", "public/permissions_ca.cert.pem",
        "private/ca.key.pem", "private/identity_ca.key.pem", "private/permissions_ca.key.pem",
        "enclaves/governance.xml", "enclaves/governance.p7s"})
    EXPECT_TRUE(fs::is_regular_file(dir_ / file)) << file;
  for (const char* file : {"cert.pem", "key.pem", "identity_ca.cert.pem", "permissions_ca.cert.pem",
                           "governance.p7s", "permissions.xml", "permissions.p7s"})
    EXPECT_TRUE(fs::is_regular_file(e / file)) << file;
  EXPECT_TRUE(fs::is_symlink(e / "identity_ca.cert.pem"));
  // Private keys are the owner's only.
  EXPECT_EQ(fs::status(e / "key.pem").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(fs::status(dir_ / "private").permissions() & fs::perms::all, fs::perms::owner_all);

  const std::string ca = (dir_ / "public/ca.cert.pem").string();
  EXPECT_TRUE(OpenSsl("verify -CAfile " + ca + " " + (e / "cert.pem").string()));
  EXPECT_TRUE(OpenSsl("smime -verify -in " + (e / "permissions.p7s").string() + " -CAfile " + ca +
                      " -out /dev/null"));
  EXPECT_TRUE(OpenSsl("smime -verify -in " + (dir_ / "enclaves/governance.p7s").string() +
                      " -CAfile " + ca + " -out /dev/null"));
  // The key is the certificate's: the same public key.
  const std::string from_key = (dir_ / "from_key.pem").string(),
                    from_cert = (dir_ / "from_cert.pem").string();
  ASSERT_TRUE(OpenSsl("pkey -in " + (e / "key.pem").string() + " -pubout -out " + from_key));
  ASSERT_TRUE(
      OpenSsl("x509 -in " + (e / "cert.pem").string() + " -noout -pubkey -out " + from_cert));
  EXPECT_EQ(ReadFile(from_key), ReadFile(from_cert));

  const auto list = ListEnclaves(dir_.string());
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].path, "/fleet/robot1");
  EXPECT_EQ(list[0].subject.rfind("OU=dds handshake ", 0), 0u) << list[0].subject;
  EXPECT_EQ(list[0].subject.substr(list[0].subject.size() - 17), ",CN=/fleet/robot1");
  // The grant names the certificate's subject.
  EXPECT_NE(ReadFile((e / "permissions.xml").string())
                .find("<subject_name>" + list[0].subject + "</subject_name>"),
            std::string::npos);
  EXPECT_EQ(list[0].role, "robot");
  EXPECT_TRUE(list[0].problems.empty()) << list[0].problems.front();
}

TEST_F(Keystore, PermissionsFollowTheRole) {
  const auto xml = [](Role role, const std::string& ns) {
    EnclaveOptions o;
    o.role = role;
    o.ros_namespace = ns;
    return PermissionsXml("/fleet/x", "CN=/fleet/x", o, "2026-01-01T00:00:00",
                          "2036-01-01T00:00:00");
  };
  const std::string robot = xml(Role::kRobot, "robot1");
  const auto publishes = [](const std::string& x, const std::string& topic) {
    const auto p = x.find("<publish>"), s = x.find("<subscribe>");
    const auto t = x.find("<topic>" + topic + "</topic>", p);
    return p != std::string::npos && t != std::string::npos && t < s;
  };
  EXPECT_TRUE(publishes(robot, "rt/robot1/*"));
  EXPECT_TRUE(publishes(robot, "rt/diagnostics"));  // its components' reports, as ROS 2 has them
  EXPECT_FALSE(publishes(robot, "rt/zenith/landmark_map"));
  EXPECT_NE(robot.find("<topic>rt/zenith/landmark_map</topic>"), std::string::npos);  // reads it
  EXPECT_NE(robot.find("<default>DENY</default>"), std::string::npos);
  EXPECT_TRUE(publishes(xml(Role::kMapServer, "fleet"), "rt/zenith/landmark_map"));
  EXPECT_TRUE(publishes(xml(Role::kOperator, ""), "rt/*/zenith/lifecycle"));
  // A monitor reads everything and publishes only for its own container.
  const std::string monitor = xml(Role::kMonitor, "monitor");
  EXPECT_NE(monitor.find("<topic>rt/*</topic>"), std::string::npos);
  EXPECT_FALSE(publishes(monitor, "rt/*"));
  EXPECT_FALSE(publishes(monitor, "rt/*/zenith/lifecycle"));
  EXPECT_TRUE(publishes(monitor, "rt/diagnostics"));
  EXPECT_TRUE(publishes(monitor, "rt/monitor/*"));  // its own container's lifecycle topics
  EXPECT_TRUE(publishes(xml(Role::kOperator, ""), "rt/diagnostics"));
}

// The GUID prefix's first two bytes a participant takes from its certificate (DDS Security
// 1.1, 9.3.3: a set bit, then the SHA-256 of the subject's DER shifted by one bit).
std::pair<int, int> GuidStartOf(const fs::path& cert) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(cert.c_str(), "r"), std::fclose);
  X509* x = PEM_read_X509(f.get(), nullptr, nullptr, nullptr);
  if (!x) return {-1, -1};
  unsigned char* bytes = nullptr;
  const int length = i2d_X509_NAME(X509_get_subject_name(x), &bytes);
  unsigned char md[32];
  SHA256(bytes, static_cast<std::size_t>(length), md);
  OPENSSL_free(bytes);
  X509_free(x);
  return {0x80 | (md[0] >> 1), ((md[0] << 7) | (md[1] >> 1)) & 0xff};
}

TEST_F(Keystore, SubjectPicksTheHandshakeSide) {
  EnclaveOptions o;
  o.handshake = Handshake::kBegin;
  CreateEnclave(dir_.string(), "/fleet/begins", o);
  o.handshake = Handshake::kAnswer;
  CreateEnclave(dir_.string(), "/fleet/answers", o);
  o.handshake = Handshake::kAny;
  CreateEnclave(dir_.string(), "/fleet/plain", o);
  const auto begins = GuidStartOf(dir_ / "enclaves/fleet/begins/cert.pem");
  EXPECT_EQ(begins.first, 0x80);
  EXPECT_LT(begins.second, 0x08);
  const auto answers = GuidStartOf(dir_ / "enclaves/fleet/answers/cert.pem");
  EXPECT_EQ(answers.first, 0xff);
  EXPECT_GE(answers.second, 0xf8);
  const auto list = ListEnclaves(dir_.string());
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[2].path, "/fleet/plain");
  EXPECT_EQ(list[2].subject, "CN=/fleet/plain");  // as `ros2 security` makes them
  char begins_hex[8];
  std::snprintf(begins_hex, sizeof begins_hex, "%02x%02x", begins.first, begins.second);
  EXPECT_EQ(list[1].guid_prefix.substr(0, 4), begins_hex);  // list: answers, begins, plain
  EXPECT_EQ(list[1].guid_prefix.size(), 12u);
  for (const auto& e : list) EXPECT_TRUE(e.problems.empty()) << e.path;
  EXPECT_THROW(ParseHandshakeDds("opendds"), InputError);
}

TEST_F(Keystore, ListFindsWhatIsBroken) {
  EnclaveOptions o;
  o.role = Role::kMonitor;
  CreateEnclave(dir_.string(), "/site/monitor", o);
  CreateEnclave(dir_.string(), "/site/tampered", o);
  CreateEnclave(dir_.string(), "/site/stranger", o);
  // A permissions document changed after signing.
  const fs::path tampered = dir_ / "enclaves/site/tampered/permissions.p7s";
  std::string signed_text = ReadFile(tampered.string());
  signed_text.replace(signed_text.find("<default>DENY</default>"), 23, "<default>ALLOW</default>");
  WriteFileAtomic(tampered.string(), signed_text);
  // A certificate from another keystore's CA.
  const fs::path other = dir_.string() + "_other";
  fs::remove_all(other);
  CreateKeystore(other.string());
  CreateEnclave(other.string(), "/site/stranger", o);
  fs::copy_file(other / "enclaves/site/stranger/cert.pem", dir_ / "enclaves/site/stranger/cert.pem",
                fs::copy_options::overwrite_existing);
  fs::remove_all(other);

  const auto list = ListEnclaves(dir_.string());
  ASSERT_EQ(list.size(), 3u);
  EXPECT_TRUE(list[0].problems.empty());   // /site/monitor
  ASSERT_EQ(list[1].problems.size(), 2u);  // /site/stranger: another CA's, not its key's
  EXPECT_NE(list[1].problems[0].find("key.pem: not the key of"), std::string::npos)
      << list[1].problems[0];
  EXPECT_NE(list[1].problems[1].find("identity CA"), std::string::npos) << list[1].problems[1];
  ASSERT_EQ(list[2].problems.size(), 1u);  // /site/tampered
  EXPECT_NE(list[2].problems[0].find("permissions.p7s: signature not valid"), std::string::npos)
      << list[2].problems[0];
}

// An enclave whose certificate expired (re-issued by the CA with `openssl ca` for 2020).
TEST_F(Keystore, CheckFindsAnExpiredCertificate) {
  EnclaveOptions o;
  CreateEnclave(dir_.string(), "/site/old", o);
  const fs::path e = dir_ / "enclaves/site/old", ca_dir = dir_ / "ca_db";
  fs::create_directories(ca_dir);
  WriteFileAtomic((ca_dir / "index.txt").string(), "");
  WriteFileAtomic((ca_dir / "serial").string(), "01\n");
  WriteFileAtomic((ca_dir / "ca.cnf").string(),
                  "[ca]\ndefault_ca = z\n[z]\ndatabase = " + (ca_dir / "index.txt").string() +
                      "\nnew_certs_dir = " + ca_dir.string() +
                      "\nserial = " + (ca_dir / "serial").string() +
                      "\ndefault_md = sha256\npolicy = p\n[p]\ncommonName = supplied\n");
  ASSERT_TRUE(OpenSsl("req -new -key " + (e / "key.pem").string() +
                      " -subj '/CN=\\/site\\/old' -out " + (ca_dir / "old.csr").string()));
  ASSERT_TRUE(OpenSsl("ca -batch -notext -config " + (ca_dir / "ca.cnf").string() + " -cert " +
                      (dir_ / "public/ca.cert.pem").string() + " -keyfile " +
                      (dir_ / "private/ca.key.pem").string() + " -in " +
                      (ca_dir / "old.csr").string() + " -out " + (e / "cert.pem").string() +
                      " -startdate 20200101000000Z -enddate 20200102000000Z"));
  const EnclaveInfo info = CheckEnclave(e.string());
  ASSERT_FALSE(info.problems.empty());
  EXPECT_NE(info.problems[0].find("cert.pem: expired on 2020-01-02T00:00:00Z"), std::string::npos)
      << info.problems[0];
}

TEST_F(Keystore, RefusesWhatItCannotMake) {
  EnclaveOptions o;
  EXPECT_THROW(CreateKeystore(dir_.string()), InputError);  // exists
  EXPECT_THROW(CreateEnclave(dir_.string(), "fleet/robot1", o), InputError);
  EXPECT_THROW(CreateEnclave(dir_.string(), "/fleet/1robot", o), InputError);
  EXPECT_THROW(CreateEnclave(dir_.string(), "/fleet//robot", o), InputError);
  EXPECT_THROW(CreateEnclave((dir_ / "nowhere").string(), "/fleet/robot1", o), InputError);
  CreateEnclave(dir_.string(), "/fleet/robot1", o);
  try {
    CreateEnclave(dir_.string(), "/fleet/robot1", o);
    FAIL() << "made twice";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("exists already"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ParseRole("admin"), InputError);
}

}  // namespace
}  // namespace zenith::security
