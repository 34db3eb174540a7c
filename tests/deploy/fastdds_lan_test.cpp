// deploy/fastdds-lan.xml opens the network, and only it does, and only with DDS-Security
// (deploy/pki.sh identities) unless --insecure is given (then with a warning): tried between two
// network namespaces this test makes itself (`unshare -n`, as root), joined by a veth pair standing
// for the workbench LAN. The server runs with the LAN profile in one; in the other, a client with
// the LAN profile gets its answer across the link, and a client with the default (loopback only)
// finds no server. And the profile as shipped, with its placeholder address, is refused rather
// than left reporting ready with no socket. Nothing here reaches the machine's real network.
// Skipped where namespaces cannot be made (not root, or no CAP_SYS_ADMIN in a container).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "tests/deploy/deploy_test_support.hpp"

namespace colocate {
namespace {

namespace fs = std::filesystem;

using deploy_testing::Read;

// The shipped profile with its placeholder interface address replaced by this host's.
void WriteProfileFor(const std::string& address, const fs::path& path) {
  std::string xml = Read(COLOCATE_LAN_PROFILE);
  ASSERT_NE(xml.find("<address>192.168.10.20</address>"), std::string::npos)
      << "the shipped profile's interfaceWhiteList placeholder moved";
  xml = std::regex_replace(xml, std::regex("<address>192\\.168\\.10\\.20</address>"),
                           "<address>" + address + "</address>");
  std::ofstream(path) << xml;
}

class FastddsLanTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::geteuid() != 0) GTEST_SKIP() << "network namespaces need root";
    if (std::system("unshare -n true > /dev/null 2>&1") != 0) {
      GTEST_SKIP() << "unshare -n is not permitted here";
    }
    if (std::system("command -v ip > /dev/null 2>&1") != 0) GTEST_SKIP() << "no ip(8)";
    dir_ = fs::temp_directory_path() / ("colocate-lan-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  fs::path dir_;
};

TEST_F(FastddsLanTest, TheLanProfileCrossesTheLinkAndTheDefaultStaysOnLoopback) {
  WriteProfileFor("192.168.10.10", dir_ / "server.xml");
  WriteProfileFor("192.168.10.20", dir_ / "client.xml");
  const std::string d = dir_.string();
  const std::string init =
      std::string("'") + COLOCATE_BINARY + "' db init --db '" + d + "/colocate.db' > /dev/null";
  ASSERT_EQ(std::system(init.c_str()), 0);
  ASSERT_EQ(std::system(
                ("'" + std::string(COLOCATE_PKI_SCRIPT) + "' '" + d + "/pki' > /dev/null").c_str()),
            0);
  // Run inside `unshare -n`: the server's namespace (192.168.10.10 on va) and, as a child made
  // with `unshare -n`, the client's (192.168.10.20 on vb). Multicast discovery routes over the
  // link. Every process is stopped on exit; the namespaces go with them.
  std::ofstream(dir_ / "lan.sh") << R"(D=")" << d << R"("
C=")" << COLOCATE_BINARY << R"("
S=")" << COLOCATE_SERVER_BINARY << R"("
ip link set lo up
ip link add va type veth peer name vb || exit 10
ip addr add 192.168.10.10/24 dev va
ip link set va up
ip route add 239.0.0.0/8 dev va
unshare -n sh -c "touch $D/in-namespace; while [ ! -e $D/go ]; do sleep 0.05; done;
  ip link set lo up; ip addr add 192.168.10.20/24 dev vb && ip link set vb up &&
  ip route add 239.0.0.0/8 dev vb && touch $D/ready; sleep 120" &
client_ns=$!
trap 'kill $server $client_ns 2>/dev/null; wait 2>/dev/null' EXIT
# Only once the child runs inside its namespace may vb move there: moved earlier, it would land
# in this namespace (the child's pid still in it) and the client would have no link.
for i in $(seq 400); do [ -e $D/in-namespace ] && break; sleep 0.05; done
[ -e $D/in-namespace ] || exit 12
ip link set vb netns $client_ns || exit 13
touch $D/go
for i in $(seq 400); do [ -e $D/ready ] && break; sleep 0.05; done
[ -e $D/ready ] || exit 11
# Without --security the LAN profile is refused; with --insecure it runs, warning.
"$S" --db $D/refused.db --profiles $D/server.xml --domain 8 > $D/refused.log 2>&1
echo $? > $D/refused.rc
"$S" --db $D/insecure.db --profiles $D/server.xml --domain 9 --insecure > $D/insecure.log 2>&1 &
insecure=$!
nsenter -t $client_ns -n "$C" history --profiles $D/client.xml --domain 9 --insecure \
  --timeout-s 20 > $D/insecure.out 2>&1
echo $? > $D/insecure.rc
kill $insecure; wait $insecure
"$S" --db $D/colocate.db --profiles $D/server.xml --domain 7 --security $D/pki/server \
  > $D/server.log 2>&1 &
server=$!
nsenter -t $client_ns -n "$C" history --profiles $D/client.xml --domain 7 --timeout-s 20 \
  --security $D/pki/admin > $D/lan.out 2>&1
echo $? > $D/lan.rc
nsenter -t $client_ns -n "$C" history --domain 7 --timeout-s 3 --security $D/pki/admin \
  > $D/loopback.out 2>&1
echo $? > $D/loopback.rc
)";
  const std::string command =
      "timeout 90 unshare -n sh '" + d + "/lan.sh' > '" + d + "/script.log' 2>&1";
  const int status = std::system(command.c_str());
  ASSERT_EQ(status, 0) << Read(dir_ / "script.log") << Read(dir_ / "server.log");

  // Across the link with the LAN profile: the server's history (empty) comes back.
  EXPECT_EQ(Read(dir_ / "lan.rc"), "0\n") << Read(dir_ / "lan.out") << Read(dir_ / "server.log");
  EXPECT_NE(Read(dir_ / "lan.out").find("kind"), std::string::npos) << Read(dir_ / "lan.out");
  EXPECT_NE(Read(dir_ / "server.log").find("profile " + d + "/server.xml"), std::string::npos)
      << Read(dir_ / "server.log");
  // Without security the LAN profile is refused, naming the way out; with --insecure the
  // server runs and warns, and an insecure client reaches it.
  EXPECT_EQ(Read(dir_ / "refused.rc"), "1\n") << Read(dir_ / "refused.log");
  EXPECT_NE(Read(dir_ / "refused.log").find("opens the network, and no DDS-Security identity"),
            std::string::npos)
      << Read(dir_ / "refused.log");
  EXPECT_NE(Read(dir_ / "refused.log").find("--security DIR/NAME"), std::string::npos);
  EXPECT_EQ(Read(dir_ / "refused.log").find("ready"), std::string::npos);
  EXPECT_EQ(Read(dir_ / "insecure.rc"), "0\n") << Read(dir_ / "insecure.out");
  EXPECT_NE(Read(dir_ / "insecure.log").find("WARNING: colocate-server"), std::string::npos)
      << Read(dir_ / "insecure.log");
  EXPECT_NE(Read(dir_ / "insecure.log").find("WITHOUT DDS-Security (--insecure)"),
            std::string::npos);
  EXPECT_NE(Read(dir_ / "insecure.out").find("WITHOUT DDS-Security"), std::string::npos)
      << "the insecure client did not warn: " << Read(dir_ / "insecure.out");
  // The same client with the default: loopback only, so the server across the link is never
  // found.
  EXPECT_NE(Read(dir_ / "loopback.rc"), "0\n");
  EXPECT_NE(Read(dir_ / "loopback.out").find("no Colocate server answered on domain 7"),
            std::string::npos)
      << Read(dir_ / "loopback.out");
}

// Shipped as it is, the profile names a placeholder address (192.168.10.20). On a host without
// it Fast DDS would open no socket and the server would report ready, reaching nobody: the
// server refuses to start and says what to edit.
TEST_F(FastddsLanTest, TheShippedPlaceholderAddressIsRefusedWhereTheHostLacksIt) {
  const std::string d = dir_.string();
  const std::string init =
      std::string("'") + COLOCATE_BINARY + "' db init --db '" + d + "/colocate.db' > /dev/null";
  ASSERT_EQ(std::system(init.c_str()), 0);
  const std::string command = std::string("timeout 60 unshare -n sh -c \"ip link set lo up; '") +
                              COLOCATE_SERVER_BINARY + "' --db '" + d +
                              "/colocate.db' --profiles '" + COLOCATE_LAN_PROFILE +
                              "' --domain 7\" > '" + d + "/server.log' 2>&1";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1) << Read(dir_ / "server.log");
  const std::string log = Read(dir_ / "server.log");
  EXPECT_NE(log.find("whitelists 192.168.10.20"), std::string::npos) << log;
  EXPECT_NE(log.find("Set interfaceWhiteList"), std::string::npos) << log;
  EXPECT_EQ(log.find("ready"), std::string::npos) << log;
}

}  // namespace
}  // namespace colocate
