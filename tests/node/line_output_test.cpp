// LineBuf: lines written piecewise by several threads of several processes into one pipe arrive
// whole, each exactly once; an unfinished line waits for its newline or an explicit flush.
#include "coplan/line_output.hpp"

#include <map>
#include <ostream>
#include <sstream>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>
#include <sys/wait.h>

namespace coplan {
namespace {

constexpr int kLinesPerThread = 2000;
constexpr int kThreads = 2;

// One thread's lines, each written in five pieces (as `std::cerr << a << b << ...` does).
void WriteLines(std::ostream& os, int process, int thread) {
  for (int i = 0; i < kLinesPerThread; ++i)
    os << "process " << process << " thread " << thread << " line " << i << "\n";
}

void WriteFromThreads(LineBuf& buf, int process) {
  std::ostream os(&buf);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) threads.emplace_back([&os, process, t] { WriteLines(os, process, t); });
  for (auto& th : threads) th.join();
}

std::string ReadAll(int fd) {
  std::string all;
  char chunk[4096];
  ssize_t n;
  while ((n = ::read(fd, chunk, sizeof chunk)) > 0) all.append(chunk, static_cast<std::size_t>(n));
  return all;
}

TEST(LineBuf, LinesFromThreadsAndProcessesArriveWholeAndOnce) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(fds[0]);
    LineBuf buf(fds[1]);
    WriteFromThreads(buf, 1);
    ::_exit(0);
  }
  std::thread parent_writer([&] {
    LineBuf buf(fds[1]);
    WriteFromThreads(buf, 0);
    ::close(fds[1]);
  });
  const std::string all = ReadAll(fds[0]);  // ends when both writers have closed their ends
  parent_writer.join();
  ::close(fds[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);

  std::map<std::string, int> seen;
  std::istringstream in(all);
  std::string line;
  while (std::getline(in, line)) ++seen[line];
  int whole = 0;
  for (int p = 0; p < 2; ++p)
    for (int t = 0; t < kThreads; ++t)
      for (int i = 0; i < kLinesPerThread; ++i) {
        const std::string want =
            "process " + std::to_string(p) + " thread " + std::to_string(t) + " line " + std::to_string(i);
        EXPECT_EQ(seen[want], 1) << want;
        whole += seen[want] == 1;
      }
  EXPECT_EQ(whole, 2 * kThreads * kLinesPerThread);
  EXPECT_EQ(seen.size(), static_cast<std::size_t>(2 * kThreads * kLinesPerThread))
      << "split or merged lines in the pipe";
}

TEST(LineBuf, AnUnfinishedLineWaitsForItsNewlineOrAFlush) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  LineBuf buf(fds[1]);
  std::ostream os(&buf);
  os << "half";
  ::close(fds[1]);
  fds[1] = -1;
  // Nothing written yet: reopen a pipe to see what a flush hands on.
  EXPECT_EQ(ReadAll(fds[0]), "");
  ::close(fds[0]);

  ASSERT_EQ(::pipe(fds), 0);
  LineBuf buf2(fds[1]);
  std::ostream os2(&buf2);
  os2 << "first " << 1 << "\nsecond";
  os2.flush();
  ::close(fds[1]);
  EXPECT_EQ(ReadAll(fds[0]), "first 1\nsecond");
  ::close(fds[0]);
}

}  // namespace
}  // namespace coplan
