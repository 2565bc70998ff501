// runtime.rt_priority's scheduling helpers (common/process realtime_sched.hpp).
#include "coplan/realtime_sched.hpp"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sched.h>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <sys/types.h>

namespace coplan {
namespace {

int Policy() { return sched_getscheduler(0); }
int Priority() {
  sched_param p{};
  sched_getparam(0, &p);
  return p.sched_priority;
}

// The thread is put back to SCHED_OTHER when the test ends, whatever it asserted.
struct BackToOther {
  ~BackToOther() {
    sched_param p{};
    sched_setscheduler(0, SCHED_OTHER, &p);
  }
};

TEST(RealtimeSched, FifoIsSetAndWorkOffTheCriticalPathRunsBelowItThenComesBack) {
  const BackToOther restore;
  std::string why;
  if (!SetFifoPriority(5, &why))
    GTEST_SKIP() << "SCHED_FIFO not permitted here (" << why << "): needs root or CAP_SYS_NICE";
  EXPECT_EQ(Policy(), SCHED_FIFO);
  EXPECT_EQ(Priority(), 5);
  {
    const OffCriticalPath background(5);
    EXPECT_EQ(Policy(), SCHED_OTHER);
  }
  EXPECT_EQ(Policy(), SCHED_FIFO);
  EXPECT_EQ(Priority(), 5);
  {
    const OffCriticalPath off(0);  // runtime.rt_priority = 0: nothing changes
    EXPECT_EQ(Policy(), SCHED_FIFO);
  }
}

TEST(RealtimeSched, AnImpossiblePriorityIsRefusedWithTheReason) {
  const BackToOther restore;
  std::string why;
  EXPECT_FALSE(SetFifoPriority(1000, &why));
  EXPECT_FALSE(why.empty());
  EXPECT_NE(Policy(), SCHED_FIFO);
}

// This process's threads: tid -> (policy, the CPU it last ran on), from /proc/self/task/TID/stat
// (fields 39 processor and 41 policy, counted after the command's closing parenthesis).
std::map<int, std::pair<int, int>> Threads() {
  std::map<int, std::pair<int, int>> out;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream f(e.path() / "stat");
    std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const size_t close = text.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(text.substr(close + 2));  // field 3 (state) onwards
    std::string field;
    int cpu = -1, policy = -1;
    for (int n = 3; rest >> field; ++n) {
      if (n == 39) cpu = std::stoi(field);
      if (n == 41) {
        policy = std::stoi(field);
        break;
      }
    }
    out[std::stoi(e.path().filename().string())] = {policy, cpu};
  }
  return out;
}

// runtime.keep_awake: one SCHED_IDLE spinner on each CPU this process may use, every one on its
// own CPU, all gone when the object is.
TEST(RealtimeSched, KeepAwakeRunsOneIdleSpinnerPerAllowedCpuAndStopsThemAll) {
  cpu_set_t allowed;
  ASSERT_EQ(sched_getaffinity(0, sizeof allowed, &allowed), 0);
  const int cpus = CPU_COUNT(&allowed);
  const size_t before = Threads().size();
  {
    const CpuKeepAwake off(false);
    EXPECT_EQ(off.threads(), 0);
    EXPECT_EQ(Threads().size(), before);
  }
  {
    const CpuKeepAwake awake(true);
    EXPECT_EQ(awake.threads(), cpus);
    // Spinning threads show the CPU they run on once scheduled there; wait for it (bounded).
    std::map<int, int> idle_on_cpu;  // CPU -> spinners seen on it
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < until) {
      idle_on_cpu.clear();
      for (const auto& [tid, pc] : Threads())
        if (pc.first == SCHED_IDLE) ++idle_on_cpu[pc.second];
      bool each = static_cast<int>(idle_on_cpu.size()) == cpus;
      for (const auto& [cpu, n] : idle_on_cpu) each = each && n == 1 && CPU_ISSET(cpu, &allowed);
      if (each) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    EXPECT_EQ(static_cast<int>(idle_on_cpu.size()), cpus);
    for (const auto& [cpu, n] : idle_on_cpu) {
      EXPECT_EQ(n, 1) << "CPU " << cpu;
      EXPECT_TRUE(CPU_ISSET(cpu, &allowed)) << "CPU " << cpu;
    }
    EXPECT_NE(Policy(), SCHED_IDLE);  // the calling thread is left as it was
  }
  EXPECT_EQ(Threads().size(), before);
}

}  // namespace
}  // namespace coplan
