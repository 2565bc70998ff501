// Every key of the schema, set to each of a dozen hostile values on coplan-sim's command line:
// the run either exits 2 naming the key, or runs to a summary whose every number is finite and
// which judged itself sane. The keys come from the schema's descriptor (no hand list), so a key
// added to scenario.proto is tried without a line here.
#include <cmath>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <spawn.h>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include "scenario.pb.h"

extern char** environ;

namespace coplan {
namespace {

const std::string kBin = std::string(COPLAN_BINARY_DIR) + "/bin/";
const std::string kScenario = std::string(COPLAN_SOURCE_DIR) + "/deploy/scenarios/default.json";
// The bound on one case: a run that takes longer is a hang.
constexpr int kCaseSeconds = 30;
// Long enough to run every role's step and for the paper's identifier to leave its start (at 20
// steps default.json's D-hat is still negative, -0.044, which the summary flags; at 60 it is
// 0.0048), short enough for 2000 runs.
constexpr int kSteps = 60;

// Every leaf key: "section.key"; a repeated message's fields through its first element
// ("formations.0.radius_m", the default scenario has one); a repeated scalar by its own name.
std::vector<std::string> SchemaKeys() {
  namespace pb = google::protobuf;
  std::vector<std::string> keys;
  std::function<void(const pb::Descriptor*, const std::string&)> walk = [&](const pb::Descriptor* d,
                                                                            const std::string& prefix) {
    for (int i = 0; i < d->field_count(); ++i) {
      const pb::FieldDescriptor* f = d->field(i);
      const std::string key = prefix + f->name();
      if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE)
        walk(f->message_type(), key + (f->is_repeated() ? ".0." : "."));
      else keys.push_back(key);
    }
  };
  walk(config::Scenario::descriptor(), "");
  return keys;
}

std::vector<std::string> HostileValues() {
  return {"nan",    "inf",    "-inf",       "-1", "0",   "1e308",
          "-1e308", "1e-300", "2147483648", "",   "abc", std::string(100000, 'x')};
}

// Exit status of argv (-1 for a signal), its stderr in *err.
int Spawn(const std::vector<std::string>& args, const std::string& err_path, std::string* err) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return -2;
  int status = 0;
  waitpid(pid, &status, 0);
  std::ifstream in(err_path);
  std::stringstream ss;
  ss << in.rdbuf();
  *err = ss.str().substr(0, 2000);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The first non-finite number in a summary ("" when all are finite). JSON has no NaN: the
// summary writes null for one, so a null is a non-finite number too.
std::string NonFinite(const nlohmann::json& j, const std::string& at) {
  if (j.is_null()) return at;
  if (j.is_number_float() && !std::isfinite(j.get<double>())) return at;
  if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string bad = NonFinite(it.value(), at + "." + it.key());
      if (!bad.empty()) return bad;
    }
  if (j.is_array())
    for (size_t i = 0; i < j.size(); ++i) {
      const std::string bad = NonFinite(j[i], at + "[" + std::to_string(i) + "]");
      if (!bad.empty()) return bad;
    }
  return "";
}

// Whether a refusal names the key: the key itself ("formations.0.radius_m" is written
// "formations[0].radius_m" in messages), or its section with its own name ("estimator.ensemble:
// huber_sigma must be below gate_sigma"), or the list that holds it ("formations[0].offsets: a
// formation needs at least 3 agents", when setting offsets.0.x_m made a list of one).
bool Names(const std::string& err, const std::string& key) {
  std::string bracket = key;
  for (size_t at = bracket.find(".0."); at != std::string::npos; at = bracket.find(".0.", at))
    bracket.replace(at, 3, "[0].");
  if (err.find(key) != std::string::npos || err.find(bracket) != std::string::npos) return true;
  const size_t dot = bracket.rfind('.');
  if (dot == std::string::npos) return false;
  const std::string section = bracket.substr(0, dot), leaf = bracket.substr(dot + 1);
  if (err.find(section) != std::string::npos && err.find(leaf) != std::string::npos) return true;
  const size_t list = bracket.rfind("[0]");
  return list != std::string::npos && err.find(bracket.substr(0, list) + ":") != std::string::npos;
}

class EveryKey : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryKey, HostileValuesAreRefusedNamingTheKeyOrRunSane) {
  const std::string key = GetParam();
  const std::string dir = ::testing::TempDir() + "/coplan_every_key_" + key;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::vector<std::string> base = {"timeout",
                                   "-s",
                                   "KILL",
                                   std::to_string(kCaseSeconds),
                                   kBin + "coplan-sim",
                                   "--quiet",
                                   "--no-figures",
                                   "--config",
                                   kScenario,
                                   "--set",
                                   "time.steps=" + std::to_string(kSteps)};
  // An estimator's own keys are tried with that estimator on.
  for (const char* kind : {"ensemble", "source"})
    if (key.rfind(std::string("estimator.") + kind + ".", 0) == 0) {
      base.push_back("--set");
      base.push_back(std::string("estimator.kind=") + kind);
    }
  for (const std::string& v : HostileValues()) {
    const std::string shown = v.size() > 20 ? "<" + std::to_string(v.size()) + " characters>" : "'" + v + "'";
    std::vector<std::string> args = base;
    args.insert(args.end(), {"--out", dir + "/out", "--set", key + "=" + v});
    std::filesystem::remove_all(dir + "/out");
    std::string err;
    const int rc = Spawn(args, dir + "/stderr.txt", &err);
    if (rc == 2) {
      EXPECT_TRUE(Names(err, key)) << key << "=" << shown << " refused without naming the key: " << err;
      continue;
    }
    ASSERT_EQ(rc, 0) << key << "=" << shown << ": exit " << rc << " (-1: killed, a crash or past " << kCaseSeconds
                     << " s)\n"
                     << err;
    std::ifstream in(dir + "/out/summary.json");
    ASSERT_TRUE(in.good()) << key << "=" << shown << ": exit 0 without a summary";
    const nlohmann::json s = nlohmann::json::parse(in);
    EXPECT_EQ(NonFinite(s, "summary"), "") << key << "=" << shown << ": a non-finite number";
    EXPECT_TRUE(s.value("sane", false)) << key << "=" << shown << ": "
                                        << s.value("sanity_flags", nlohmann::json()).dump();
  }
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Schema, EveryKey, ::testing::ValuesIn(SchemaKeys()),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           std::string n = i.param;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

TEST(EveryKey, TheWalkSeesTheWholeSchema) {
  const std::vector<std::string> keys = SchemaKeys();
  EXPECT_GE(keys.size(), 150u) << "the schema's leaf keys";
  for (const char* k : {"time.steps", "field.solver", "formations.0.radius_m", "model.terms", "runtime.rate"})
    EXPECT_NE(std::find(keys.begin(), keys.end(), k), keys.end()) << k;
}

}  // namespace
}  // namespace coplan
