#include "dvf_rt/daemon/message_auth.hpp"

#include <sodium.h>
#include <sys/stat.h>

#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace dvf_rt {
namespace {

constexpr int kHeadBytes = kTrailerBytes - crypto_auth_hmacsha256_BYTES;  // before the tag
static_assert(crypto_auth_hmacsha256_BYTES == kTrailerFields[5].bytes, "the tag is HMAC-SHA256");

void put64(uint8_t* p, int64_t v) {
  const auto u = static_cast<uint64_t>(v);
  for (int i = 0; i < 8; ++i) p[i] = static_cast<uint8_t>(u >> (56 - 8 * i));
}
int64_t get64(const uint8_t* p) {
  uint64_t u = 0;
  for (int i = 0; i < 8; ++i) u = (u << 8) | p[i];
  return static_cast<int64_t>(u);
}

void init_sodium() {
  if (sodium_init() < 0) throw std::runtime_error("libsodium could not start");
}

// HMAC-SHA256 of channel | 0 | message | trailer head.
void tag_of(const Key& key, const std::string& channel, const uint8_t* message, int size,
            const uint8_t* head, uint8_t* tag) {
  crypto_auth_hmacsha256_state st;
  crypto_auth_hmacsha256_init(&st, key.data(), key.size());
  const uint8_t zero = 0;
  crypto_auth_hmacsha256_update(&st, reinterpret_cast<const uint8_t*>(channel.data()),
                                channel.size());
  crypto_auth_hmacsha256_update(&st, &zero, 1);
  crypto_auth_hmacsha256_update(&st, message, static_cast<unsigned long long>(size));
  crypto_auth_hmacsha256_update(&st, head, kHeadBytes);
  crypto_auth_hmacsha256_final(&st, tag);
}

}  // namespace

const char* role_name(Role role) { return kRoleNames[static_cast<int>(role)]; }

bool parse_role(const std::string& name, Role* role) {
  for (int r = 0; r < kRoles; ++r) {
    if (name == kRoleNames[r]) {
      *role = static_cast<Role>(r);
      return true;
    }
  }
  return false;
}

const char* auth_refusal_name(AuthRefusal reason) {
  return kAuthRefusalNames[static_cast<int>(reason)];
}

Key read_key_file(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) throw std::invalid_argument(path + ": no such key file");
  if ((st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    throw std::invalid_argument(path +
                                ": readable by group or others; expected mode 0600 "
                                "(chmod 600 " +
                                path + ")");
  }
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::string hex = text.str();
  while (!hex.empty() && (hex.back() == '\n' || hex.back() == '\r')) hex.pop_back();
  Key key{};
  size_t n = 0;
  if (hex.size() != 2 * kKeyBytes ||
      sodium_hex2bin(key.data(), key.size(), hex.data(), hex.size(), nullptr, &n, nullptr) != 0 ||
      n != key.size()) {
    throw std::invalid_argument(path + ": expected 64 hex digits (dvf-rt keygen writes one)");
  }
  return key;
}

RoleKeys read_role_keys(const std::string& folder) {
  RoleKeys keys;
  for (int r = 0; r < kRoles; ++r) {
    const std::string path = folder + "/" + kRoleNames[r] + ".key";
    struct stat st {};
    if (stat(path.c_str(), &st) != 0) continue;
    keys.key[r] = read_key_file(path);
    keys.has[r] = true;
  }
  return keys;
}

Signer::Signer(Role role, const Key& key) : role_(role), key_(key) {
  init_sodium();
  randombytes_buf(&epoch_, sizeof epoch_);
}

void Signer::sign(const std::string& channel, const void* data, int size, int64_t stamp_us,
                  std::vector<uint8_t>* out) {
  const auto* message = static_cast<const uint8_t*>(data);
  out->resize(static_cast<size_t>(size + kTrailerBytes));
  std::memcpy(out->data(), message, static_cast<size_t>(size));
  uint8_t* head = out->data() + size;
  std::memcpy(head, kTrailerMagic, 4);
  head[4] = static_cast<uint8_t>(role_);
  put64(head + 5, epoch_);
  put64(head + 13, ++counter_);
  put64(head + 21, stamp_us);
  tag_of(key_, channel, message, size, head, head + kHeadBytes);
}

bool has_trailer(const void* data, int size) noexcept {
  return size >= kTrailerBytes &&
         std::memcmp(static_cast<const uint8_t*>(data) + size - kTrailerBytes, kTrailerMagic, 4) ==
             0;
}

StreamAuthenticator::StreamAuthenticator(Role role, const std::array<Key, kRoles>& keys,
                                         const std::array<bool, kRoles>& has_key, double window)
    : role_(role), keys_(keys), has_key_(has_key), window_us_(static_cast<int64_t>(window * 1e6)) {
  init_sodium();
}

AuthResult StreamAuthenticator::check(const std::string& channel, const void* data, int size,
                                      int64_t now_us) noexcept {
  AuthResult r;
  const auto* bytes = static_cast<const uint8_t*>(data);
  if (!has_trailer(data, size)) return r;  // kUnsigned
  const int n = size - kTrailerBytes;
  const uint8_t* head = bytes + n;
  const int claimed = head[4];
  uint8_t tag[crypto_auth_hmacsha256_BYTES];
  const auto verifies = [&](int role) {
    if (role < 0 || role >= kRoles || !has_key_[role]) return false;
    tag_of(keys_[role], channel, bytes, n, head, tag);
    return sodium_memcmp(tag, head + kHeadBytes, sizeof tag) == 0;  // constant time
  };
  const int own = static_cast<int>(role_);
  if (claimed != own || !verifies(own)) {
    r.refusal =
        claimed != own && verifies(claimed) ? AuthRefusal::kWrongRole : AuthRefusal::kBadTag;
    return r;
  }
  const int64_t epoch = get64(head + 5), counter = get64(head + 13), stamp = get64(head + 21);
  Sender* known = nullptr;
  Sender* oldest = &senders_[0];
  for (Sender& s : senders_) {
    if (s.used && s.epoch == epoch) known = &s;
    if (!s.used || (oldest->used && s.stamp_us < oldest->stamp_us)) oldest = &s;
  }
  if (known != nullptr && counter <= known->counter) {
    r.refusal = AuthRefusal::kReplayed;
    return r;
  }
  if (stamp > now_us + window_us_ || stamp < now_us - window_us_) {
    r.refusal = AuthRefusal::kStale;
    return r;
  }
  if (known == nullptr) {  // a sender not heard before (or long gone): its first message
    known = oldest;
    known->used = true;
    known->epoch = epoch;
    r.new_sender = true;
  }
  known->counter = counter;
  known->stamp_us = stamp;
  r.ok = true;
  return r;
}

}  // namespace dvf_rt
