// A stand-in SenseAir K30 on a pseudo-terminal for tests: the master side answers each read-CO2
// request per a script (a reply of 400 + the request's number ppm, a corrupted reply, silence,
// or closing the device); the slave side is the device a driver opens.
#pragma once
#include <atomic>
#include <fcntl.h>
#include <poll.h>
#include <stdexcept>
#include <stdlib.h>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include "coplan/k30.hpp"

namespace coplan::testing {

enum class Answer { kReply, kCorrupt, kSilent, kClose };

// The master side of a pty, answering requests in a thread.
class FakeSensor {
 public:
  explicit FakeSensor(std::vector<Answer> script) : script_(std::move(script)) {
    master_ = posix_openpt(O_RDWR | O_NOCTTY);
    if (master_ < 0 || grantpt(master_) != 0 || unlockpt(master_) != 0) throw std::runtime_error("no pty");
    slave_ = ptsname(master_);
    thread_ = std::thread([this] { Serve(); });
  }
  ~FakeSensor() {
    stop_ = true;
    thread_.join();
    if (master_ >= 0) close(master_);
  }
  const std::string& device() const { return slave_; }
  int requests() const { return requests_; }

 private:
  void Serve() {
    std::vector<uint8_t> in;
    size_t next = 0;
    while (!stop_ && master_ >= 0) {
      pollfd p{master_, POLLIN, 0};
      if (poll(&p, 1, 20) <= 0) continue;  // 20 ms: the stop flag's poll period
      uint8_t b[64];
      const ssize_t n = read(master_, b, sizeof b);
      if (n <= 0) continue;  // EIO while no slave is open
      in.insert(in.end(), b, b + n);
      while (in.size() >= 7) {
        const bool request = std::vector<uint8_t>(in.begin(), in.begin() + 7) ==
                             std::vector<uint8_t>{0xFE, 0x44, 0x00, 0x08, 0x02, 0x9F, 0x25};
        in.erase(in.begin(), in.begin() + (request ? 7 : 1));
        if (!request) continue;
        ++requests_;
        const Answer a = next < script_.size() ? script_[next++] : Answer::kReply;
        auto reply = k30::ReadCo2Reply(static_cast<uint16_t>(400 + requests_));
        if (a == Answer::kCorrupt) reply[3] ^= 0x10;
        if (a == Answer::kClose) {
          close(master_);
          master_ = -1;
          return;
        }
        if (a != Answer::kSilent) (void)!write(master_, reply.data(), reply.size());
      }
    }
  }
  std::vector<Answer> script_;
  int master_ = -1;
  std::string slave_;
  std::atomic<bool> stop_{false};
  std::atomic<int> requests_{0};
  std::thread thread_;
};

}  // namespace coplan::testing
