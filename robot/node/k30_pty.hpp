// coplan-robot-sim --pty: the robot's readings served as a SenseAir K30 on a pseudo-terminal, so
// coplan-agent's serial driver (agent.sensor = k30) reads a byte stream, not a mock. The master
// side answers each read-CO2 request (k30.hpp) with the latest reading; the slave side is
// reachable at a fixed path (a symbolic link, as udev names a USB adapter), which is what
// agent.k30.device names. Faults for tests: a corrupted reply, a silent sensor, the device gone.
#pragma once
#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>

namespace coplan {

class K30Pty {
 public:
  // Creates the pty and the link at `link` (an existing link there is replaced; any other file
  // is an error). Throws std::runtime_error naming the path and the reason.
  explicit K30Pty(std::string link);
  ~K30Pty();
  K30Pty(const K30Pty&) = delete;
  K30Pty& operator=(const K30Pty&) = delete;
  // The reading the next replies carry (ppm, clipped to the K30's 16-bit range). Before the
  // first one the sensor does not answer (it is warming up).
  void SetPpm(double ppm);
  // Faults: the next reply goes out with a wrong CRC; no reply for `for_s` seconds; the device
  // closes (the link dangles) and a new pty appears at the link after `for_s` seconds.
  void CorruptNextReply();
  void SilenceFor(std::chrono::duration<double> for_s);
  void CloseFor(std::chrono::duration<double> for_s);
  long long requests() const { return requests_; }
  const std::string& link() const { return link_; }

 private:
  void Open();
  void Close();
  void Serve();
  std::string link_;
  std::mutex mu_;  // master_ and the fault state
  int master_ = -1;
  std::chrono::steady_clock::time_point silent_until_{}, closed_until_{};
  bool corrupt_next_ = false;
  std::atomic<int> ppm_{-1};
  std::atomic<long long> requests_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace coplan
