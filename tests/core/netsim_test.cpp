#include <gtest/gtest.h>

#include "coplan/netsim_core.hpp"

namespace coplan::netsim {
namespace {

Frame EthFrame(uint8_t dst, uint8_t src, size_t payload = 50) {
  Frame f(14 + payload, 0);
  f[5] = dst;
  f[11] = src;
  f[12] = 0x88;  // not IPv4
  f[13] = 0xb5;
  return f;
}

TEST(NetsimSwitch, FloodsUnknownLearnsAndForwardsToOnePort) {
  Switch sw(std::vector<Impairment>(3), 1);
  std::vector<int> out;
  auto rec = [&](int p, const Frame&) { out.push_back(p); };
  sw.Receive(0, EthFrame(2, 1), 0.0);  // host 1 on port 0 -> unknown host 2: flood
  sw.Deliver(0.0, rec);
  EXPECT_EQ(out, (std::vector<int>{1, 2}));
  out.clear();
  sw.Receive(2, EthFrame(1, 2), 0.0);  // host 2 answers from port 2: host 1 is known on port 0
  sw.Deliver(0.0, rec);
  EXPECT_EQ(out, (std::vector<int>{0}));
  out.clear();
  sw.Receive(0, EthFrame(2, 1), 0.0);  // now host 2 is known on port 2
  sw.Deliver(0.0, rec);
  EXPECT_EQ(out, (std::vector<int>{2}));
}

TEST(NetsimSwitch, DelaysBothDirectionsOfAnImpairedPortInOrder) {
  std::vector<Impairment> imp(2);
  imp[0] = {0.010, 0.020, 0, 0};
  Switch sw(imp, 1);
  std::vector<double> at;
  sw.Receive(0, EthFrame(9, 1), 1.0);  // in on port 0: +10 ms
  sw.Receive(1, EthFrame(1, 9), 1.0);  // out on port 0: +20 ms
  EXPECT_DOUBLE_EQ(sw.NextDue(), 1.010);
  sw.Deliver(1.009, [&](int, const Frame&) { at.push_back(1.009); });
  EXPECT_TRUE(at.empty());
  sw.Deliver(1.010, [&](int p, const Frame&) {
    EXPECT_EQ(p, 1);
    at.push_back(1.010);
  });
  sw.Deliver(1.030, [&](int p, const Frame&) {
    EXPECT_EQ(p, 0);
    at.push_back(1.030);
  });
  EXPECT_EQ(at.size(), 2u);
  EXPECT_TRUE(std::isinf(sw.NextDue()));
}

TEST(NetsimSwitch, LossRateMatchesAndIsReproducibleForASeed) {
  constexpr int kFrames = 20000;
  constexpr double kLoss = 0.05;
  // Binomial standard deviation of the rate: sqrt(p(1-p)/n) = 0.0015; 4 sigma.
  constexpr double kTol = 0.006;
  auto run = [&](uint64_t seed) {
    std::vector<Impairment> imp(2);
    imp[0].loss_in = kLoss;
    Switch sw(imp, seed);
    for (int i = 0; i < kFrames; ++i) sw.Receive(0, EthFrame(2, 1), 0.0);
    sw.Deliver(0.0, [](int, const Frame&) {});
    return sw.Stats()[0].rx_dropped;
  };
  const auto a = run(7);
  EXPECT_NEAR(static_cast<double>(a) / kFrames, kLoss, kTol);
  EXPECT_EQ(run(7), a);
  EXPECT_NE(run(8), a);
}

TEST(NetsimSwitch, RefusesLossOutsideTheUnitInterval) {
  std::vector<Impairment> imp(2);
  imp[1].loss_out = 1.0;
  EXPECT_THROW(Switch(imp, 1), std::invalid_argument);
}

// A UDP/IPv4 frame as a checksum-offloading veth hands it over: checksum field not final.
TEST(NetsimChecksum, CompletesTheUdpChecksum) {
  // 10.0.0.1:1000 -> 10.0.0.2:2000, payload "abc"; checksum worked out by hand per RFC 768:
  // pseudo-header 0a00+0001+0a00+0002+0011+000b, header 03e8+07d0+000b, data 6162+6300.
  Frame f = {0,  0, 0, 0,  0, 2, 0, 0,  0, 0, 0, 1,    0x08, 0x00, 0x45, 0, 0,  31,   0,    0,   0,   0,  64,
             17, 0, 0, 10, 0, 0, 1, 10, 0, 0, 2, 0x03, 0xe8, 0x07, 0xd0, 0, 11, 0x12, 0x34, 'a', 'b', 'c'};
  ASSERT_TRUE(CompleteL4Checksum(f));
  uint32_t sum = 0x0a00 + 0x0001 + 0x0a00 + 0x0002 + 0x0011 + 0x000b + 0x03e8 + 0x07d0 + 0x000b + 0x6162 + 0x6300;
  while (sum >> 16) sum = (sum & 0xffff) + (sum >> 16);
  const uint16_t want = static_cast<uint16_t>(~sum);
  EXPECT_EQ((f[40] << 8) | f[41], want);
  Frame not_ip = EthFrame(1, 2);
  EXPECT_FALSE(CompleteL4Checksum(not_ip));
}

}  // namespace
}  // namespace coplan::netsim
