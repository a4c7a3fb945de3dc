// A strict reader of the LCM log format (the same rules as python/dvf_rt/logfile.py): every
// intact event up to the first damage, and where and what that damage is. LCM's own reader
// skips ahead to the next sync word or stops without a word; a replay must know what it lost.
//
// Each event: sync word 0xEDA1DA01, event number (int64), timestamp [us] (int64), channel
// length (int32), data length (int32), channel, data; all big-endian.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace dvf_rt {

struct LogEvent {
  int64_t offset = 0;  // [byte] where the event starts
  int64_t number = 0;
  int64_t utime = 0;  // [us] the logger's time stamp
  std::string_view channel;
  const uint8_t* data = nullptr;
  int32_t size = 0;  // [byte] of data
};

class LogReader {
 public:
  // Reads the whole file; throws std::runtime_error when it cannot be read.
  explicit LogReader(const std::string& path);
  const std::vector<LogEvent>& events() const { return events_; }  // views into the file
  const std::string& damage() const { return damage_; }            // what is wrong, "" when intact
  int64_t damage_offset() const { return damage_offset_; }         // [byte] where it starts, or -1
  int64_t damage_event() const { return damage_event_; }  // the event number expected there

 private:
  std::vector<uint8_t> raw_;
  std::vector<LogEvent> events_;
  std::string damage_;
  int64_t damage_offset_ = -1, damage_event_ = -1;
};

}  // namespace dvf_rt
