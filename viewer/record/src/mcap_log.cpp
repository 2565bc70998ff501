#define MCAP_IMPLEMENTATION
#include "coplan/mcap_log.hpp"

#include <stdexcept>
#include <vector>

#include <mcap/reader.hpp>
#include <mcap/writer.hpp>

namespace coplan {

struct McapLog::Impl {
  mcap::McapWriter writer;
  std::vector<mcap::ChannelId> channels;  // by MissionView channel index
  std::vector<uint32_t> sequence;
  bool open = false;
};

McapLog::McapLog(const std::string& path) : impl_(std::make_unique<Impl>()) {
  mcap::McapWriterOptions opts("coplan");
  opts.compression = mcap::Compression::Zstd;
  const mcap::Status s = impl_->writer.open(path, opts);
  if (!s.ok()) throw std::runtime_error(path + ": cannot write the recording (" + s.message + ")");
  impl_->open = true;
  std::map<std::string, mcap::SchemaId> schemas;  // one schema per type name
  for (const ChannelSpec& c : MissionView::Channels()) {
    auto it = schemas.find(c.schema_name);
    if (it == schemas.end()) {
      mcap::Schema schema(c.schema_name, c.schema_encoding, c.schema);
      impl_->writer.addSchema(schema);
      it = schemas.emplace(c.schema_name, schema.id).first;
    }
    mcap::Channel channel(c.topic, c.encoding, it->second);
    impl_->writer.addChannel(channel);
    impl_->channels.push_back(channel.id);
  }
  impl_->sequence.assign(impl_->channels.size(), 0);
}

McapLog::~McapLog() { Close(); }

void McapLog::Close() {
  if (!impl_->open) return;
  impl_->writer.close();
  impl_->open = false;
}

void McapLog::Write(const ViewMessage& m, int64_t publish_time_ns) {
  if (!impl_->open) throw std::runtime_error("McapLog::Write after Close");
  if (m.channel < 0 || static_cast<size_t>(m.channel) >= impl_->channels.size())
    throw std::invalid_argument("McapLog::Write: no channel " + std::to_string(m.channel));
  mcap::Message msg;
  msg.channelId = impl_->channels[static_cast<size_t>(m.channel)];
  msg.sequence = ++impl_->sequence[static_cast<size_t>(m.channel)];
  msg.logTime = static_cast<mcap::Timestamp>(m.log_time_ns);
  msg.publishTime = static_cast<mcap::Timestamp>(publish_time_ns > 0 ? publish_time_ns : m.log_time_ns);
  msg.dataSize = m.payload.size();
  msg.data = reinterpret_cast<const std::byte*>(m.payload.data());
  const mcap::Status s = impl_->writer.write(msg);
  if (!s.ok()) throw std::runtime_error("recording: " + s.message);
  ++written_;
}

void ReadMcap(const std::string& path, const std::function<bool(const LoggedMessage&)>& f) {
  mcap::McapReader reader;
  const mcap::Status s = reader.open(path);
  if (!s.ok()) throw std::runtime_error(path + ": " + s.message);
  std::string problem;
  auto on_problem = [&](const mcap::Status& p) {
    if (problem.empty()) problem = p.message;
  };
  for (const mcap::MessageView& v : reader.readMessages(on_problem)) {
    LoggedMessage m;
    m.topic = v.channel->topic;
    m.message_encoding = v.channel->messageEncoding;
    if (v.schema) m.schema_name = v.schema->name, m.schema_encoding = v.schema->encoding;
    m.log_time_ns = static_cast<int64_t>(v.message.logTime);
    m.publish_time_ns = static_cast<int64_t>(v.message.publishTime);
    m.data = reinterpret_cast<const uint8_t*>(v.message.data);
    m.size = v.message.dataSize;
    if (!f(m)) break;
  }
  reader.close();
  if (!problem.empty()) throw std::runtime_error(path + ": " + problem);
}

}  // namespace coplan
