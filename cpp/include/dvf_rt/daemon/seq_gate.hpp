// Which messages of a stream are new, by their sequence numbers: the newest wins, older and
// duplicate ones are refused. But a stream whose numbers went back stays followable: when
// `resync_after` messages in a row, their numbers increasing, all come in older than the
// newest (the sender restarted and counts from 0 again, or one forged message jumped the count
// far ahead), the gate follows them from there. Allocation-free, for the real-time thread.
#pragma once

#include <cstdint>

namespace dvf_rt {

class SeqGate {
 public:
  explicit SeqGate(int resync_after) : resync_after_(resync_after) {}
  // Whether the message numbered `seq` is new; call in arrival order.
  bool admit(int64_t seq) noexcept {
    if (!started_ || seq > newest_) {
      started_ = true;
      newest_ = seq;
      older_ = 0;
      return true;
    }
    older_ = (older_ > 0 && seq > last_older_) ? older_ + 1 : 1;
    last_older_ = seq;
    if (older_ < resync_after_) return false;
    newest_ = seq;
    older_ = 0;
    ++resyncs_;
    return true;
  }
  // A new sender (an authenticated restart, known by its signed epoch): followed from its next.
  void restart() noexcept {
    started_ = false;
    older_ = 0;
  }
  long resyncs() const { return resyncs_; }

 private:
  int resync_after_;
  bool started_ = false;
  int64_t newest_ = 0, last_older_ = 0;
  int older_ = 0;
  long resyncs_ = 0;
};

}  // namespace dvf_rt
