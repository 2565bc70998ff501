#include "coplan/k30_port.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include "coplan/process.hpp"

namespace coplan {

K30Port::K30Port(std::string device, std::chrono::milliseconds timeout)
    : device_(std::move(device)), timeout_(timeout) {
  std::string why;
  if (!Open(&why)) throw InputError("agent.k30.device " + device_ + ": " + why);
}

K30Port::~K30Port() { Close(); }

bool K30Port::Open(std::string* why) {
  fd_ = ::open(device_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd_ < 0) {
    *why = std::string("cannot open: ") + std::strerror(errno);
    return false;
  }
  termios t{};
  if (::tcgetattr(fd_, &t) != 0) {
    *why = std::string("not a serial port: ") + std::strerror(errno);
    Close();
    return false;
  }
  ::cfmakeraw(&t);                              // 8 data bits, no parity, no echo, no line editing
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB);  // one stop bit
  t.c_cflag |= CLOCAL | CREAD;
  ::cfsetispeed(&t, B9600);
  ::cfsetospeed(&t, B9600);
  if (::tcsetattr(fd_, TCSANOW, &t) != 0) {
    *why = std::string("cannot set 9600 8N1: ") + std::strerror(errno);
    Close();
    return false;
  }
  return true;
}

void K30Port::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool K30Port::Read(uint16_t* ppm) {
  if (fd_ < 0) {
    std::string why;
    if (!Open(&why)) {
      ++counts_.reopen_failures;
      return false;
    }
  }
  // A reply that came after the last call's timeout would answer this request: drop it.
  ::tcflush(fd_, TCIFLUSH);
  parser_.Reset();
  const auto request = k30::ReadCo2Request();
  if (::write(fd_, request.data(), request.size()) != static_cast<ssize_t>(request.size())) {
    ++counts_.disconnects;
    Close();
    return false;
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout_;
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    pollfd p{fd_, POLLIN, 0};
    const int ready = left.count() > 0 ? ::poll(&p, 1, static_cast<int>(left.count())) : 0;
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) {
      ++counts_.timeouts;
      return false;
    }
    uint8_t buf[64];
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
    if (n <= 0) {  // end of file or an I/O error: the device went away
      ++counts_.disconnects;
      Close();
      return false;
    }
    parser_.Feed(buf, static_cast<size_t>(n));
    if (parser_.Next(ppm)) {
      ++counts_.readings;
      return true;
    }
  }
}

std::string K30Port::Describe(const Counts& c) {
  return "K30 readings " + std::to_string(c.readings) + ", timeouts " + std::to_string(c.timeouts) + ", CRC errors " +
         std::to_string(c.crc_errors) + ", disconnects " + std::to_string(c.disconnects) + ", reopen failures " +
         std::to_string(c.reopen_failures);
}

const K30Port::Counts& K30Port::counts() const {
  counts_.crc_errors = parser_.crc_errors();
  counts_.skipped_bytes = parser_.skipped_bytes();
  return counts_;
}

}  // namespace coplan
