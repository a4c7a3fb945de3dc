// Authenticated messages on the bus (docs/security.md). A signed message is the LCM message
// followed by a trailer, which every LCM decoder ignores (it reads the message and stops):
//
//   "DVFA" (4) | role (1) | epoch (8) | counter (8) | stamp_us (8) | tag (32)
//
// integers big-endian; epoch: a random number drawn when the sender starts; counter: 1, 2, ...
// per message since; stamp_us: the sender's wall clock when it signed; tag: HMAC-SHA256 under
// the role's key of the channel name, a zero byte, the message and the trailer before the tag
// (libsodium). One key per role; a stream takes only its own role's messages.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "dvf_rt/common/channels.hpp"

namespace dvf_rt {

const char* role_name(Role role);  // kRoleNames (common/channels.hpp)
bool parse_role(const std::string& name, Role* role);

constexpr int kKeyBytes = 32;
// The trailer's fields and their widths [bytes], in order (the Python signer reads them).
struct TrailerField {
  const char* name;
  int bytes;
};
constexpr char kTrailerMagic[] = "DVFA";  // its 4 characters, without the terminating zero
constexpr TrailerField kTrailerFields[] = {{"magic", 4},   {"role", 1},     {"epoch", 8},
                                           {"counter", 8}, {"stamp_us", 8}, {"tag", 32}};
constexpr int trailer_bytes() {
  int n = 0;
  for (const TrailerField& f : kTrailerFields) n += f.bytes;
  return n;
}
constexpr int kTrailerBytes = trailer_bytes();
using Key = std::array<uint8_t, kKeyBytes>;

// A key file: 64 hex digits and an optional newline, readable by its owner only. Throws
// std::invalid_argument saying what is wrong (group- or world-readable, malformed, missing).
Key read_key_file(const std::string& path);

// Whether the bytes end in a trailer (are signed, validly or not).
bool has_trailer(const void* data, int size) noexcept;

// Why a message was refused, in status_t.auth_refused's order.
enum class AuthRefusal : int8_t {
  kUnsigned = 0,   // no trailer
  kBadTag = 1,     // the tag does not verify under the stream's role key (a wrong key, a flip)
  kWrongRole = 2,  // signed, and verifies, under another role's key
  kStale = 3,      // its stamp is further than the window from this host's wall clock
  kReplayed = 4,   // its sender's counter did not advance: a copy of a message already taken
};
constexpr int kAuthRefusals = 5;
constexpr const char* kAuthRefusalNames[kAuthRefusals] = {"unsigned", "bad tag", "wrong role",
                                                          "stale", "replayed"};
const char* auth_refusal_name(AuthRefusal reason);

class Signer {
 public:
  Signer(Role role, const Key& key);  // with a fresh random epoch
  // `data` (an encoded message for `channel`) with its trailer appended, into `out`.
  void sign(const std::string& channel, const void* data, int size, int64_t stamp_us,
            std::vector<uint8_t>* out);
  int64_t epoch() const { return epoch_; }

 private:
  Role role_;
  Key key_;
  int64_t epoch_;
  int64_t counter_ = 0;
};

struct AuthResult {
  bool ok = false;
  AuthRefusal refusal = AuthRefusal::kUnsigned;  // when not ok
  bool new_sender = false;                       // ok, and the first of its epoch
};

// The check of one stream (one thread: the receive side). Keeps the senders it has heard, each
// by its epoch with its newest counter, so that a copy is refused; a sender it has not heard is
// taken only within the freshness window (a copy from before this daemon started is stale).
class StreamAuthenticator {
 public:
  // `keys[r]`: role r's key, or none (`has_key[r]` false). `window` [s].
  StreamAuthenticator(Role role, const std::array<Key, kRoles>& keys,
                      const std::array<bool, kRoles>& has_key, double window);
  AuthResult check(const std::string& channel, const void* data, int size, int64_t now_us) noexcept;

 private:
  struct Sender {
    int64_t epoch = 0, counter = 0, stamp_us = 0;
    bool used = false;
  };
  Role role_;
  std::array<Key, kRoles> keys_;
  std::array<bool, kRoles> has_key_;
  int64_t window_us_;
  std::array<Sender, 16> senders_;
};

// The role keys of a deployment from a folder holding ROLE.key files (console.key, ...); a
// role whose file is missing has no key. Throws std::invalid_argument for a bad file.
struct RoleKeys {
  std::array<Key, kRoles> key{};
  std::array<bool, kRoles> has{};
};
RoleKeys read_role_keys(const std::string& folder);

}  // namespace dvf_rt
