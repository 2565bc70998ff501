#include "records.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>
#include <sys/wait.h>

namespace coplan {

namespace {

// The step after the last one in DIR/trace.csv (-1 when it has no row): where a run stopped.
int StepAfterTrace(const std::string& dir) {
  std::ifstream f(dir + "/trace.csv");
  std::string line, last;
  std::getline(f, line);  // header
  while (std::getline(f, line))
    if (!line.empty() && line.find(',') != std::string::npos) last = line;
  if (last.empty()) return -1;
  try {
    return std::stoi(last.substr(0, last.find(','))) + 1;
  } catch (const std::exception&) {
    return -1;
  }
}

}  // namespace

// A run that did not complete says why in DIR/summary.json: the mapper's partial summary gets the
// cause and the failed process; when the mapper wrote none (it was the one that died), a summary
// of the cause alone, stopped at the step after the trace's last row.
void RecordCause(const std::string& dir, const std::string& process, const std::string& cause) {
  const std::string path = dir + "/summary.json";
  nlohmann::json j = nlohmann::json::object();
  {
    std::ifstream in(path);
    if (in) {
      try {
        j = nlohmann::json::parse(in);
      } catch (const nlohmann::json::exception&) {
        j = nlohmann::json::object();  // a summary cut mid-write: replaced by the cause
      }
    }
  }
  if (!j.is_object()) j = nlohmann::json::object();
  j["complete"] = false;
  j["cause"] = cause;
  if (!process.empty()) j["failed_process"] = process;
  if (!j.contains("interrupted_at_step")) {
    const int at = StepAfterTrace(dir);
    j["interrupted_at_step"] = at >= 0 ? nlohmann::json(at) : nlohmann::json(nullptr);
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << "\n";
    if (!out) {
      std::cerr << "coplan-launch: cannot write " << path << "\n";
      return;
    }
  }
  std::filesystem::rename(tmp, path);
  std::cerr << "coplan-launch: " << path << " records the cause: " << cause << "\n";
}

// DIR/processes.json: each process's exit, CPU seconds and peak resident memory (its share of a
// shared truth file's pages included: every process maps the same pages).
void WriteProcesses(const std::string& out, const std::vector<Child>& children, bool truth_shared) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& c : children) {
    const auto secs = [](const timeval& t) {
      return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
    };
    nlohmann::json p = {{"role", RoleName(c.role)}, {"index", c.index}, {"done", c.done}};
    if (c.done) {
      p["exit"] = WIFEXITED(c.status) ? WEXITSTATUS(c.status) : 128 + WTERMSIG(c.status);
      p["cpu_user_s"] = secs(c.usage.ru_utime);
      p["cpu_sys_s"] = secs(c.usage.ru_stime);
      p["max_rss_mib"] = static_cast<double>(c.usage.ru_maxrss) / 1024.0;
    }
    list.push_back(p);
  }
  std::ofstream(out + "/processes.json")
      << nlohmann::json{{"processes", list}, {"truth", truth_shared ? "shared" : "each"}}.dump(1) << "\n";
}

}  // namespace coplan
