// Which messages of a stream are new (daemon/seq_gate.hpp).
#include <gtest/gtest.h>

#include "dvf_rt/daemon/seq_gate.hpp"

using dvf_rt::SeqGate;

TEST(SeqGate, TheNewestWinsOlderAndDuplicatesAreRefused) {
  SeqGate g(50);
  EXPECT_TRUE(g.admit(10));
  EXPECT_TRUE(g.admit(12));  // a gap is fine: STALE is the safety machine's business
  EXPECT_FALSE(g.admit(12));
  EXPECT_FALSE(g.admit(11));
  EXPECT_TRUE(g.admit(13));
  EXPECT_EQ(g.resyncs(), 0);
}

TEST(SeqGate, ASenderThatRestartsItsCountIsFollowedAgainAfterResyncAfterMessages) {
  SeqGate g(50);
  for (int s = 0; s < 1000; ++s) ASSERT_TRUE(g.admit(s));
  int refused = 0;
  int s = 0;
  while (!g.admit(s++)) ++refused;  // the device restarted: 0, 1, 2, ...
  EXPECT_EQ(refused, 49);
  EXPECT_TRUE(g.admit(s));  // and from there on as usual
  EXPECT_FALSE(g.admit(s));
  EXPECT_EQ(g.resyncs(), 1);
}

TEST(SeqGate, OneForgedJumpAheadDoesNotLockTheRealStreamOut) {
  SeqGate g(50);
  for (int s = 0; s < 100; ++s) g.admit(s);
  EXPECT_TRUE(g.admit(int64_t{1} << 62));  // forged
  int s = 100, refused = 0;
  while (!g.admit(s++)) ++refused;
  EXPECT_EQ(refused, 49);
}

TEST(SeqGate, DuplicatesAndShuffledOldOnesDoNotCountTowardAResync) {
  SeqGate g(5);
  g.admit(100);
  for (int k = 0; k < 100; ++k) EXPECT_FALSE(g.admit(50));  // one old message, repeated
  for (int k = 0; k < 100; ++k) EXPECT_FALSE(g.admit(k % 2 ? 60 : 61));  // not increasing
  EXPECT_EQ(g.resyncs(), 0);
}
