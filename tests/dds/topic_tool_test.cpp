// coplan-topic as a user runs it, across vendors, inside this test's private network namespace.
#include <cstdio>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "coplan/json_codec.hpp"
#include "coplan/messages.hpp"

namespace {

const std::string kTool = std::string(COPLAN_BINARY_DIR) + "/bin/coplan-topic";

struct Out {
  int rc;
  std::string text;
};

Out Sh(const std::string& cmd) {
  Out o{-1, ""};
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return o;
  char buf[4096];
  while (fgets(buf, sizeof buf, p)) o.text += buf;
  const int st = pclose(p);
  o.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return o;
}

void EchoSeesPub(const std::string& echo_vendor, const std::string& pub_vendor, int domain) {
  const std::string json =
      R"({"agent_id": 7, "formation_id": 1, "step": 42, "stamp_ns": 42000000000, "x_m": 1.25, "y_m": 2.5, "value": 812.5, "noise_std": 20, "valid": true})";
  const std::string d = " --domain " + std::to_string(domain);
  // echo waits (with a timeout) for one sample; pub waits until the echo's reader has matched.
  const Out o = Sh("(" + kTool + " echo Measurement --count 1 --timeout 30 --dds " + echo_vendor + d +
                   " > /tmp/coplan_echo_" + std::to_string(domain) + ".txt & E=$!; " + kTool + " pub Measurement '" +
                   json + "' --dds " + pub_vendor + d + " --timeout 30; P=$?; wait $E; R=$?; cat /tmp/coplan_echo_" +
                   std::to_string(domain) + ".txt; exit $((P + R)))");
  ASSERT_EQ(o.rc, 0) << o.text;
  // The echoed JSON line (pub may add a note on stderr).
  const size_t at = o.text.find("\n{");
  const size_t b = o.text.rfind('{', 0) == 0 ? 0 : (at == std::string::npos ? 0 : at + 1);
  const std::string line = o.text.substr(b, o.text.find('\n', b) - b);
  EXPECT_TRUE(coplan::FromJson<coplan::wire::Measurement>(line) == coplan::FromJson<coplan::wire::Measurement>(json))
      << o.text;
}

TEST(CoplanTopic, EchoOnCycloneShowsPubOnFast) { EchoSeesPub("cyclone", "fast", 31); }
TEST(CoplanTopic, EchoOnFastShowsPubOnCyclone) { EchoSeesPub("fast", "cyclone", 32); }

TEST(CoplanTopic, ListShowsATopicSomeoneEchoes) {
  const Out o =
      Sh("(" + kTool + " echo Parameters --timeout 15 --count 1 --dds fast --domain 33 >/dev/null & E=$!; " + kTool +
         " list --dds cyclone --domain 33 --duration 15 --expect 1; kill $E; wait $E 2>/dev/null; true)");
  EXPECT_NE(o.text.find("coplan/Parameters\tcoplan::msg::Parameters"), std::string::npos) << o.text;
}

TEST(CoplanTopic, BadInputExitsTwoWithAOneLineMessage) {
  struct Case {
    std::string args, needle;
  } cases[] = {
      {"echo Waypoint --dds lava", "--dds"},
      {"echo Waypoint --domain 300", "--domain"},
      {"echo Sideways", "Sideways"},
      {"pub Waypoint '{\"agent_id\": \"x\"}'", "agent_id"},
      {"pub Waypoint '{\"agentid\": 3}'", "agentid"},
      {"pub Waypoint '{bad'", "malformed"},
      {"pub CenterEstimate '{\"q_now\": [1, 2]}'", "q_now"},
      {"pub Waypoint '{}' --interface eth0", "eth0"},
      {"pub Waypoint '{\"x_m\": 1e999}'", "malformed"},       // exited 1 on the overflow
      {"pub FieldMap '{\"values\": [1e300]}'", "values[0]"},  // a float field: 1e300 would be inf
  };
  for (const auto& c : cases) {
    const Out o = Sh(kTool + " " + c.args);
    EXPECT_EQ(o.rc, 2) << c.args << "\n" << o.text;
    EXPECT_NE(o.text.find(c.needle), std::string::npos) << c.args << "\n" << o.text;
    EXPECT_EQ(std::count(o.text.begin(), o.text.end(), '\n'), 1) << c.args << "\n" << o.text;
  }
}

}  // namespace
