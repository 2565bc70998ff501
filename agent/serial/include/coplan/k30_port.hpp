// The K30 CO2 sensor on a serial port (agent.sensor = k30): 9600 baud 8N1, raw; one read-CO2
// exchange per call (k30.hpp has the protocol and its sources). Every failure is a counted
// invalid reading, never a reused value: no reply within the timeout, a corrupted reply, the
// device gone (a USB adapter unplugged; the port is reopened on the next call).
#pragma once
#include <chrono>
#include <cstdint>
#include <string>

#include "coplan/k30.hpp"

namespace coplan {

class K30Port {
 public:
  struct Counts {
    long long readings = 0;    // valid replies
    long long timeouts = 0;    // no valid reply within the timeout
    long long crc_errors = 0;  // corrupted replies dropped
    long long skipped_bytes = 0;
    long long disconnects = 0;  // the device went away (read error or end of file)
    long long reopen_failures = 0;
  };
  // Opens the device; throws InputError naming it when it cannot be opened or configured.
  K30Port(std::string device, std::chrono::milliseconds timeout);
  ~K30Port();
  K30Port(const K30Port&) = delete;
  K30Port& operator=(const K30Port&) = delete;
  // One exchange: the request, then the reply within the timeout. False (and counted) when there
  // is no valid reply; *ppm is then untouched.
  bool Read(uint16_t* ppm);
  const Counts& counts() const;
  // "K30 readings N, timeouts N, CRC errors N, disconnects N, reopen failures N".
  static std::string Describe(const Counts& c);

 private:
  bool Open(std::string* why);
  void Close();
  std::string device_;
  std::chrono::milliseconds timeout_;
  int fd_ = -1;
  k30::ReplyParser parser_;
  mutable Counts counts_;
};

}  // namespace coplan
