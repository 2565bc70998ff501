// Cyclone's discovery topology on the command line (--discovery-index, --discovery-peer): what is
// taken, and every malformed or misplaced value refused naming it. No DDS is opened.
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "coplan/node_cli.hpp"

namespace coplan {
namespace {

TransportCli CycloneServer() {
  setenv("COPLAN_UNAUTHENTICATED_OK", "1", 1);  // no security warning on stderr
  TransportCli t;
  t.dds = "cyclone";
  t.discovery = "server";
  return t;
}

// The InputError's message for t (empty when it is taken).
std::string Refusal(const TransportCli& t) {
  try {
    ToTransportOptions(t, "test");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(DiscoveryOptions, IndexAndIndexPeersAreTaken) {
  TransportCli t = CycloneServer();
  t.discovery_index = 6;
  t.discovery_peers = {"127.0.0.1:7", "10.213.0.4:119"};
  const TransportOptions o = ToTransportOptions(t, "test");
  EXPECT_EQ(o.discovery.participant_index, 6);
  ASSERT_EQ(o.discovery.index_peers.size(), 2u);
  EXPECT_EQ(o.discovery.index_peers[0].address, "127.0.0.1");
  EXPECT_EQ(o.discovery.index_peers[0].index, 7);
  EXPECT_EQ(o.discovery.index_peers[1].address, "10.213.0.4");
  EXPECT_EQ(o.discovery.index_peers[1].index, 119);
  EXPECT_EQ(CycloneDiscoveryPort(0, 7), 7424);  // 7400 + 10 + 2 x 7: the DDSI default mapping
  EXPECT_EQ(CycloneDiscoveryPort(1, 0), 7660);
}

TEST(DiscoveryOptions, MalformedPeersAreRefusedNamingThem) {
  for (const std::string bad :
       {"127.0.0.1", "127.0.0.1:", "127.0.0.1:x", "127.0.0.1:7x", "127.0.0.1:120", "127.0.0.1:-1"}) {
    TransportCli t = CycloneServer();
    t.discovery_peers = {bad};
    const std::string why = Refusal(t);
    EXPECT_NE(why.find("--discovery-peer '" + bad + "'"), std::string::npos) << bad << ": " << why;
  }
  TransportCli t = CycloneServer();
  t.discovery_peers = {"mapper-host:3"};
  EXPECT_NE(Refusal(t).find("'mapper-host' is not an IPv4 address"), std::string::npos) << Refusal(t);
}

TEST(DiscoveryOptions, TheTopologyIsCyclonesServerModeOnly) {
  TransportCli fast = CycloneServer();
  fast.dds = "fast";
  fast.discovery_index = 6;
  EXPECT_NE(Refusal(fast).find("Cyclone DDS's server mode"), std::string::npos) << Refusal(fast);
  TransportCli simple = CycloneServer();
  simple.discovery = "simple";
  simple.discovery_peers = {"127.0.0.1:7"};
  EXPECT_NE(Refusal(simple).find("Cyclone DDS's server mode"), std::string::npos) << Refusal(simple);
}

}  // namespace
}  // namespace coplan
