// Helpers for tests that run coplan programs as a user does: paths, a shell, trace comparison,
// summaries, private scenario copies.
#pragma once
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

namespace coplan::testing {

inline const std::string kBin = std::string(COPLAN_BINARY_DIR) + "/bin/";
inline const std::string kScenarios = std::string(COPLAN_SOURCE_DIR) + "/deploy/scenarios/";
// Lockstep runs over DDS must reproduce coplan-sim's trace within this relative error (the
// processes issue's rule); they are in fact bit-identical.
constexpr double kTraceRelTol = 1e-9;

// Exit code of a shell command, its output discarded.
inline int Shell(const std::string& cmd) {
  const int rc = std::system((cmd + " > /dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// Exit code and combined output of a shell command.
inline int ShellOut(const std::string& cmd, std::string* out) {
  out->clear();
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out->append(buf, n);
  const int rc = pclose(p);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

inline std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

inline void ExpectSameTrace(const std::string& a, const std::string& b) {
  const auto x = ReadCsv(a), y = ReadCsv(b);
  ASSERT_GT(x.size(), 1u) << a;
  ASSERT_EQ(x.size(), y.size()) << "row count differs";
  ASSERT_EQ(x[0], y[0]) << "header differs";
  for (size_t r = 1; r < x.size(); ++r) {
    ASSERT_EQ(x[r].size(), y[r].size()) << "row " << r;
    for (size_t c = 0; c < x[r].size(); ++c) {
      const double u = std::stod(x[r][c]), v = std::stod(y[r][c]);
      ASSERT_LE(std::abs(u - v), kTraceRelTol * std::max(1.0, std::max(std::abs(u), std::abs(v))))
          << "row " << r << " column " << x[0][c] << ": " << x[r][c] << " vs " << y[r][c];
    }
  }
}

inline nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}
inline nlohmann::json Summary(const std::string& dir) { return ReadJson(dir + "/summary.json"); }

// A private copy of a scenario, so that one test's processes can be told apart from others'.
inline std::string PrivateScenario(const std::string& name, const std::string& tag) {
  const std::string dir = ::testing::TempDir() + "/coplan_" + tag;
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name + ".json";
  std::filesystem::copy_file(kScenarios + name + ".json", path, std::filesystem::copy_options::overwrite_existing);
  return path;
}

// One mission's DDS Security material per test (and per scenario copy), by make-pki.sh.
inline std::string MakePki(const std::string& scenario, const std::string& tag, const std::string& extra = "") {
  const std::string dir = ::testing::TempDir() + "/coplan_pki_" + tag;
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(dir + ".ca");  // the CA keys, kept apart from the material a mission reads
  std::string out;
  const int rc = ShellOut(std::string(COPLAN_SOURCE_DIR) + "/deploy/security/make-pki.sh --config " + scenario +
                              " --out " + dir + " --bin " + kBin + " " + extra,
                          &out);
  EXPECT_EQ(rc, 0) << out;
  return dir;
}

// After a mission: no process of its scenario (a PrivateScenario) survived, and Fast DDS left no
// shared-memory file (coplan runs it without SHM).
inline void ExpectNothingLeft(const std::string& scenario) {
  // [c] keeps the shell running pgrep from matching its own command line.
  EXPECT_NE(Shell("pgrep -f '[c]oplan-.*" + scenario + "'"), 0) << "a process of " << scenario << " survived";
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm"))
    EXPECT_EQ(e.path().filename().string().find("fastrtps"), std::string::npos) << e.path();
}

}  // namespace coplan::testing
