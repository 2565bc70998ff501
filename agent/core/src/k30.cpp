#include "coplan/k30.hpp"

namespace coplan::k30 {
namespace {

template <size_t N>
void AppendCrc(std::array<uint8_t, N>* frame) {
  const uint16_t crc = Crc16(frame->data(), N - 2);
  (*frame)[N - 2] = static_cast<uint8_t>(crc & 0xFF);
  (*frame)[N - 1] = static_cast<uint8_t>(crc >> 8);
}

}  // namespace

uint16_t Crc16(const uint8_t* p, size_t n) {
  uint16_t crc = 0xFFFF;
  for (size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int b = 0; b < 8; ++b)
      crc = (crc & 1) ? static_cast<uint16_t>((crc >> 1) ^ 0xA001) : static_cast<uint16_t>(crc >> 1);
  }
  return crc;
}

std::array<uint8_t, 7> ReadCo2Request(uint8_t address) {
  std::array<uint8_t, 7> f = {address, kReadRam, 0x00, 0x08, 0x02, 0, 0};
  AppendCrc(&f);
  return f;
}

std::array<uint8_t, kReplySize> ReadCo2Reply(uint16_t ppm, uint8_t address) {
  std::array<uint8_t, kReplySize> f = {
      address, kReadRam, 0x02, static_cast<uint8_t>(ppm >> 8), static_cast<uint8_t>(ppm & 0xFF), 0, 0};
  AppendCrc(&f);
  return f;
}

bool ReplyParser::Next(uint16_t* ppm) {
  size_t at = 0;
  bool found = false;
  while (!found && buf_.size() - at >= 3) {
    const uint8_t* f = buf_.data() + at;
    if (f[0] != address_ || f[1] != kReadRam || f[2] != 0x02) {  // not the start of a reply
      ++at;
      ++skipped_;
      continue;
    }
    if (buf_.size() - at < kReplySize) break;  // the rest is still to come
    const uint16_t crc = Crc16(f, kReplySize - 2);
    if (f[5] != (crc & 0xFF) || f[6] != (crc >> 8)) {  // corrupted, or a false start: resync
      ++crc_errors_;
      ++at;
      ++skipped_;
      continue;
    }
    *ppm = static_cast<uint16_t>(f[3] << 8 | f[4]);
    at += kReplySize;
    found = true;
  }
  buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(at));
  return found;
}

void ReplyParser::Reset() {
  skipped_ += static_cast<long long>(buf_.size());
  buf_.clear();
}

}  // namespace coplan::k30
