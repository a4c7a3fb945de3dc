#include "dvf_rt/daemon/log_reader.hpp"

#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace dvf_rt {
namespace {

constexpr uint32_t kSync = 0xEDA1DA01;
constexpr int64_t kHeader = 28;  // sync, number, utime, channel and data lengths
constexpr uint32_t kMaxChannel = 256;
constexpr uint32_t kMaxData = 64u << 20;

uint64_t big_endian(const uint8_t* p, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}

}  // namespace

LogReader::LogReader(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  raw_.resize(static_cast<size_t>(in.tellg()));
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(raw_.data()), static_cast<std::streamsize>(raw_.size()))) {
    throw std::runtime_error(path + ": cannot be read");
  }
  const int64_t n = static_cast<int64_t>(raw_.size());
  int64_t pos = 0, expected = -1;
  auto damaged = [&](const std::string& what, int64_t number) {
    damage_ = what;
    damage_offset_ = pos;
    damage_event_ = number;
  };
  while (pos < n) {
    int64_t number = expected >= 0 ? expected : 0;
    if (n - pos < kHeader) {
      damaged("truncated: " + std::to_string(n - pos) + " bytes of an event header", number);
      return;
    }
    const uint8_t* h = raw_.data() + pos;
    const uint32_t sync = static_cast<uint32_t>(big_endian(h, 4));
    const int64_t number_read = static_cast<int64_t>(big_endian(h + 4, 8));
    const int64_t utime = static_cast<int64_t>(big_endian(h + 12, 8));
    const uint32_t clen = static_cast<uint32_t>(big_endian(h + 20, 4));
    const uint32_t dlen = static_cast<uint32_t>(big_endian(h + 24, 4));
    if (sync != kSync) {
      char what[80];
      std::snprintf(what, sizeof what, "bad sync word 0x%08X (expected 0x%08X)", sync, kSync);
      damaged(what, number);
      return;
    }
    if (expected >= 0 && number_read != expected) {
      damaged(
          "event number " + std::to_string(number_read) + ", expected " + std::to_string(expected),
          number);
      return;
    }
    number = number_read;
    if (clen == 0 || clen > kMaxChannel || dlen > kMaxData) {
      damaged("implausible lengths (channel " + std::to_string(clen) + ", data " +
                  std::to_string(dlen) + " bytes)",
              number);
      return;
    }
    const int64_t end = pos + kHeader + clen + dlen;
    if (end > n) {
      damaged("truncated: the event needs " + std::to_string(end - pos) + " bytes, " +
                  std::to_string(n - pos) + " left",
              number);
      return;
    }
    const uint8_t* body = h + kHeader;
    for (uint32_t i = 0; i < clen; ++i) {
      if (body[i] >= 0x80) {
        damaged("the channel name is not text", number);
        return;
      }
    }
    events_.push_back({pos, number, utime,
                       std::string_view(reinterpret_cast<const char*>(body), clen), body + clen,
                       static_cast<int32_t>(dlen)});
    pos = end;
    expected = number + 1;
  }
}

}  // namespace dvf_rt
