#include "k30_pty.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fcntl.h>
#include <poll.h>
#include <stdexcept>
#include <stdlib.h>
#include <unistd.h>
#include <vector>

#include <sys/stat.h>

#include "coplan/k30.hpp"

namespace coplan {

namespace {
constexpr std::chrono::milliseconds kPollPeriod{10};  // the stop flag's and the reopen's latency
}

K30Pty::K30Pty(std::string link) : link_(std::move(link)) {
  struct stat st {};
  if (lstat(link_.c_str(), &st) == 0 && !S_ISLNK(st.st_mode))
    throw std::runtime_error("--pty " + link_ + ": exists and is not a symbolic link (not replaced)");
  Open();
  thread_ = std::thread([this] { Serve(); });
}

K30Pty::~K30Pty() {
  stop_ = true;
  thread_.join();
  Close();
  unlink(link_.c_str());
}

void K30Pty::Open() {
  const int fd = posix_openpt(O_RDWR | O_NOCTTY);
  if (fd < 0 || grantpt(fd) != 0 || unlockpt(fd) != 0) {
    const std::string why = std::strerror(errno);
    if (fd >= 0) close(fd);
    throw std::runtime_error("--pty " + link_ + ": cannot create a pseudo-terminal: " + why);
  }
  const std::string slave = ptsname(fd);
  const std::string tmp = link_ + ".new";
  unlink(tmp.c_str());
  if (symlink(slave.c_str(), tmp.c_str()) != 0 || rename(tmp.c_str(), link_.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    close(fd);
    throw std::runtime_error("--pty " + link_ + ": cannot link it to " + slave + ": " + why);
  }
  master_ = fd;
}

void K30Pty::Close() {
  if (master_ >= 0) close(master_);
  master_ = -1;
}

void K30Pty::SetPpm(double ppm) { ppm_ = static_cast<int>(std::lround(std::clamp(ppm, 0.0, 65535.0))); }

void K30Pty::CorruptNextReply() {
  std::lock_guard<std::mutex> g(mu_);
  corrupt_next_ = true;
}

void K30Pty::SilenceFor(std::chrono::duration<double> for_s) {
  std::lock_guard<std::mutex> g(mu_);
  silent_until_ =
      std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(for_s);
}

void K30Pty::CloseFor(std::chrono::duration<double> for_s) {
  std::lock_guard<std::mutex> g(mu_);
  Close();  // the driver's next read sees the device gone
  closed_until_ =
      std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(for_s);
}

void K30Pty::Serve() {
  const auto request = k30::ReadCo2Request();
  std::vector<uint8_t> in;
  while (!stop_) {
    int fd;
    {
      std::lock_guard<std::mutex> g(mu_);
      if (master_ < 0 && std::chrono::steady_clock::now() >= closed_until_) {
        Open();  // the device is back (a USB adapter plugged in again)
        in.clear();
      }
      fd = master_;
    }
    if (fd < 0) {
      std::this_thread::sleep_for(kPollPeriod);
      continue;
    }
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(kPollPeriod.count())) <= 0 || !(p.revents & POLLIN)) {
      if (p.revents & (POLLHUP | POLLERR)) std::this_thread::sleep_for(kPollPeriod);  // no driver has the slave open
      continue;
    }
    uint8_t b[64];
    const ssize_t n = read(fd, b, sizeof b);
    if (n <= 0) continue;
    in.insert(in.end(), b, b + n);
    while (in.size() >= request.size()) {
      const bool is_request = std::equal(request.begin(), request.end(), in.begin());
      in.erase(in.begin(),
               in.begin() + (is_request ? static_cast<long>(request.size()) : 1));  // resynchronise on noise
      if (!is_request) continue;
      ++requests_;
      const int ppm = ppm_;
      std::lock_guard<std::mutex> g(mu_);
      if (ppm < 0 || std::chrono::steady_clock::now() < silent_until_ || master_ < 0) continue;
      auto reply = k30::ReadCo2Reply(static_cast<uint16_t>(ppm));
      if (corrupt_next_) reply[k30::kReplySize - 1] ^= 0x5A;  // the CRC's high byte
      corrupt_next_ = false;
      (void)!write(master_, reply.data(), reply.size());
    }
  }
}

}  // namespace coplan
