#include "coplan/line_output.hpp"

#include <atomic>
#include <cerrno>
#include <iostream>
#include <map>
#include <unistd.h>

namespace coplan {

LineBuf::LineBuf(int fd) : fd_(fd) {
  static std::atomic<std::uint64_t> next_id{0};
  id_ = next_id++;
}

std::string& LineBuf::Pending() {
  // One pending line per thread and buffer: threads never share (or race on) a partial line.
  thread_local std::map<std::uint64_t, std::string> pending;
  return pending[id_];
}

void LineBuf::WriteAll(const char* s, std::size_t n) const {
  while (n > 0) {
    const ssize_t w = ::write(fd_, s, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return;  // the terminal is gone: nothing left to tell it
    }
    s += w;
    n -= static_cast<std::size_t>(w);
  }
}

std::streamsize LineBuf::xsputn(const char* s, std::streamsize n) {
  std::string& line = Pending();
  for (std::streamsize i = 0; i < n; ++i) {
    line.push_back(s[i]);
    if (s[i] == '\n') {
      WriteAll(line.data(), line.size());
      line.clear();
    }
  }
  return n;
}

LineBuf::int_type LineBuf::overflow(int_type c) {
  if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
  const char ch = traits_type::to_char_type(c);
  xsputn(&ch, 1);
  return c;
}

int LineBuf::sync() {
  std::string& line = Pending();
  WriteAll(line.data(), line.size());
  line.clear();
  return 0;
}

ScopedLineOutput::ScopedLineOutput()
    : old_out_(std::cout.rdbuf()),
      old_err_(std::cerr.rdbuf()),
      err_unitbuf_((std::cerr.flags() & std::ios::unitbuf) != 0) {
  std::cout.flush();
  std::cout.rdbuf(&out_);
  std::cerr.rdbuf(&err_);
  // unitbuf would flush after every `<<` piece, handing half lines to write(2) again.
  std::cerr.unsetf(std::ios::unitbuf);
}

ScopedLineOutput::~ScopedLineOutput() {
  std::cout.flush();
  std::cerr.flush();
  std::cout.rdbuf(old_out_);
  std::cerr.rdbuf(old_err_);
  if (err_unitbuf_) std::cerr.setf(std::ios::unitbuf);
}

}  // namespace coplan
