// A mission in MCAP (the log format Foxglove and rosbag2 open): every channel of MissionView
// (the mission's topics in CDR with their IDL, the Foxglove views in JSON with their schemas),
// zstd-compressed chunks, written with the MCAP C++ library (third_party/mcap), and read back.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "coplan/foxglove_view.hpp"

namespace coplan {

// Writes one recording. Every channel is declared at open, so a reader sees the same channels
// whatever the mission sent. Not thread-safe: one writer, one thread (or a lock around Write).
class McapLog {
 public:
  // Throws std::runtime_error naming the file when it cannot be opened.
  explicit McapLog(const std::string& path);
  ~McapLog();  // closes (writes the summary and the footer)
  McapLog(const McapLog&) = delete;
  McapLog& operator=(const McapLog&) = delete;
  // publish_time_ns: the sample's own stamp (0: the log time).
  void Write(const ViewMessage& m, int64_t publish_time_ns = 0);
  void Close();
  long long written() const { return written_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  long long written_ = 0;
};

// One message of a recording as it is read back.
struct LoggedMessage {
  std::string topic, message_encoding, schema_name, schema_encoding;
  int64_t log_time_ns = 0, publish_time_ns = 0;
  const uint8_t* data = nullptr;
  size_t size = 0;
};

// Calls f on every message of the recording at path, in log-time order; f returns false to stop.
// Throws std::runtime_error naming the file and the problem (not MCAP, truncated, bad chunk).
void ReadMcap(const std::string& path, const std::function<bool(const LoggedMessage&)>& f);

}  // namespace coplan
