// K30Port (k30_port.hpp) against a stand-in sensor on a pseudo-terminal: the driver reads a
// byte stream, not a mock. The sensor side answers each request per a script: a reply, a
// corrupted reply, silence, or the device closing.
#include "coplan/k30_port.hpp"

#include <vector>

#include <gtest/gtest.h>

#include "coplan/process.hpp"

#include "../run_test_util.hpp"
#include "fake_k30.hpp"

namespace coplan {
namespace {

using coplan::testing::Answer;
using coplan::testing::FakeSensor;
using coplan::testing::kBin;
using coplan::testing::kScenarios;
using coplan::testing::ShellOut;

using namespace std::chrono_literals;
// The driver's reply timeout in these tests: the stand-in answers at once, so only the silent
// and corrupted exchanges wait it out; long enough that a loaded CI machine's scheduling of the
// stand-in's thread does not pass for a silent sensor (the real K30 answers within ~50 ms).
constexpr auto kTimeout = 1000ms;

TEST(K30Port, ReadsTheSensorsRepliesOverAPty) {
  FakeSensor sensor({});
  K30Port port(sensor.device(), kTimeout);
  for (int i = 1; i <= 3; ++i) {
    uint16_t ppm = 0;
    ASSERT_TRUE(port.Read(&ppm)) << "exchange " << i;
    EXPECT_EQ(ppm, 400 + i);  // the reply to request i
  }
  EXPECT_EQ(port.counts().readings, 3);
  EXPECT_EQ(port.counts().timeouts, 0);
}

TEST(K30Port, CorruptedAndMissingRepliesAreCountedNeverReused) {
  FakeSensor sensor({Answer::kReply, Answer::kCorrupt, Answer::kSilent, Answer::kReply});
  K30Port port(sensor.device(), kTimeout);
  uint16_t ppm = 0;
  ASSERT_TRUE(port.Read(&ppm));
  EXPECT_EQ(ppm, 401);
  ppm = 7;
  EXPECT_FALSE(port.Read(&ppm)) << "a corrupted reply is no reading";
  EXPECT_FALSE(port.Read(&ppm)) << "a silent sensor is no reading";
  EXPECT_EQ(ppm, 7) << "a failed exchange leaves the value untouched";
  ASSERT_TRUE(port.Read(&ppm));
  EXPECT_EQ(ppm, 404);
  const auto& c = port.counts();
  EXPECT_EQ(c.readings, 2);
  EXPECT_EQ(c.crc_errors, 1);
  EXPECT_EQ(c.timeouts, 2);  // the corrupted exchange ends in a timeout too: no valid reply came
}

TEST(K30Port, ADeviceThatGoesAwayIsCountedAndRetried) {
  auto sensor = std::make_unique<FakeSensor>(std::vector<Answer>{Answer::kReply, Answer::kClose});
  K30Port port(sensor->device(), kTimeout);
  uint16_t ppm = 0;
  ASSERT_TRUE(port.Read(&ppm));
  EXPECT_FALSE(port.Read(&ppm));  // the sensor side closes: end of the device
  sensor.reset();
  EXPECT_FALSE(port.Read(&ppm));  // reopening a vanished pty fails, counted; the agent goes on
  const auto& c = port.counts();
  EXPECT_EQ(c.readings, 1);
  EXPECT_EQ(c.disconnects, 1);      // the read after the close: end of file / EIO
  EXPECT_EQ(c.reopen_failures, 1);  // the pty is gone
  EXPECT_EQ(c.timeouts, 0);
}

TEST(K30Port, AMissingDeviceIsAnInputErrorNamingIt) {
  try {
    K30Port port("/nonexistent/ttyK30", kTimeout);
    FAIL() << "opened a missing device";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("agent.k30.device /nonexistent/ttyK30: cannot open"), std::string::npos)
        << e.what();
  }
  try {
    K30Port port("/dev/null", kTimeout);
    FAIL() << "took /dev/null for a serial port";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a serial port"), std::string::npos) << e.what();
  }
}

// coplan-agent --probe-sensor: a robot's K30 brought up without a mission (no DDS).
std::string Probe(const std::string& device, int readings, int* rc) {
  std::string out;
  *rc = ShellOut(kBin + "coplan-agent --config " + kScenarios +
                     "default.json --id 0 --set agent.sensor=k30 --set agent.k30.device=" + device +
                     " --set agent.k30.timeout_s=1 --probe-sensor " + std::to_string(readings),
                 &out);
  return out;
}

TEST(K30Agent, ProbeSensorPrintsEachReadingOrWhyThereWasNone) {
  FakeSensor sensor({Answer::kReply, Answer::kSilent, Answer::kCorrupt, Answer::kReply});
  int rc = -1;
  const std::string out = Probe(sensor.device(), 4, &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("reading 1: 401 ppm"), std::string::npos) << out;
  EXPECT_NE(out.find("reading 2: none (no reply within agent.k30.timeout_s)"), std::string::npos) << out;
  EXPECT_NE(out.find("reading 3: none (a corrupted reply)"), std::string::npos) << out;
  EXPECT_NE(out.find("reading 4: 404 ppm"), std::string::npos) << out;
  EXPECT_NE(out.find("K30 readings 2, timeouts 2, CRC errors 1"), std::string::npos) << out;
}

TEST(K30Agent, ProbeFailsWithoutAnyReadingAndNamesABadDevice) {
  FakeSensor silent({Answer::kSilent, Answer::kSilent});
  int rc = -1;
  std::string out = Probe(silent.device(), 2, &rc);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("no reading from the K30 on " + silent.device()), std::string::npos) << out;
  out = Probe("/nonexistent/ttyK30", 1, &rc);
  EXPECT_EQ(rc, 2) << out;  // an input error
  EXPECT_NE(out.find("agent.k30.device /nonexistent/ttyK30: cannot open"), std::string::npos) << out;
  std::string cfg;
  rc = ShellOut(
      kBin + "coplan-agent --config " + kScenarios + "default.json --id 0 --set agent.sensor=k30 --probe-sensor 1",
      &cfg);
  EXPECT_EQ(rc, 2) << cfg;
  EXPECT_NE(cfg.find("agent.k30.device"), std::string::npos) << cfg;
}

}  // namespace
}  // namespace coplan
