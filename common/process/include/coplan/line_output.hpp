// Whole lines to the terminal: every coplan process of a launch shares the launcher's stdout
// and stderr, and std::cerr writes each `<<` piece on its own, so two processes (or two threads
// of one) logging at the same moment interleave mid-line ("neighbour agent 21 silent ...").
// LineBuf keeps each thread's text until its newline and hands the whole line to one write(2),
// which a pipe takes in one piece up to PIPE_BUF (4096) bytes and a shared file at one offset.
#pragma once
#include <cstdint>
#include <iosfwd>
#include <streambuf>
#include <string>

namespace coplan {

class LineBuf : public std::streambuf {
 public:
  explicit LineBuf(int fd);
  // Writes out this thread's unfinished line (an explicit flush, std::endl, the guard's end).
  int sync() override;

 protected:
  int_type overflow(int_type c) override;
  std::streamsize xsputn(const char* s, std::streamsize n) override;

 private:
  std::string& Pending();  // this thread's text since its last newline, for this buffer
  void WriteAll(const char* s, std::size_t n) const;
  int fd_;
  std::uint64_t id_;  // never reused, unlike an address: a new buffer starts with no pending text
};

// For the life of a program's main: std::cout and std::cerr write whole lines (fd 1 and 2);
// restores the streams' own buffers, with anything unfinished written, when it ends.
class ScopedLineOutput {
 public:
  ScopedLineOutput();
  ~ScopedLineOutput();
  ScopedLineOutput(const ScopedLineOutput&) = delete;
  ScopedLineOutput& operator=(const ScopedLineOutput&) = delete;

 private:
  LineBuf out_{1}, err_{2};
  std::streambuf* old_out_;
  std::streambuf* old_err_;
  bool err_unitbuf_;
};

}  // namespace coplan
