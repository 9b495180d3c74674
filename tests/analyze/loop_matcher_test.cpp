// Feedback and corrections matched by SID unwrapped across captures.
#include <gtest/gtest.h>

#include "loop_matcher.h"

namespace edgep4 {
namespace {

constexpr std::uint64_t kLoopMs = 1000000;

TEST(LoopMatcher, KindsWhoseFirstSidsStraddleAWrapStillMatch) {
  LoopMatcher loop(kLoopMs);
  // Feedback 65 530 .. 65 545 (SIDs 65530 .. 65535, 0 .. 9); the first correction is for
  // 65 541, SID 5, and must land on the wrap after the feedback's first, not before it.
  for (std::uint64_t k = 65530; k < 65546; ++k) loop.feedback(static_cast<std::uint16_t>(k), k * kLoopMs);
  loop.correction(5, 65541 * kLoopMs + 40000);
  loop.correction(65535, 65535 * kLoopMs + 30000);
  const LoopReport r = loop.report();
  EXPECT_EQ(r.matched, 2u);
  EXPECT_EQ(r.delay_ns.min, 30000u);
  EXPECT_EQ(r.delay_ns.max, 40000u);
}

TEST(LoopMatcher, ACorrectionDoesNotMatchTheSameSidOneWrapEarlier) {
  LoopMatcher loop(kLoopMs);
  loop.feedback(7, 0);
  for (std::uint64_t k = 8; k <= 65536 + 7; ++k) loop.feedback(static_cast<std::uint16_t>(k), k * kLoopMs);
  loop.correction(7, (65536 + 7) * kLoopMs + 50000);  // answers the second SID 7
  const LoopReport r = loop.report();
  EXPECT_EQ(r.matched, 1u);
  EXPECT_EQ(r.delay_ns.max, 50000u);
}

// Corrections come only once the pose drifts: here the first 70 s after the first feedback,
// more than a SID wrap.
TEST(LoopMatcher, CorrectionsStartingAWrapAfterTheFeedbackMatchInOneCaptureAndSplitInEitherOrder) {
  constexpr std::uint64_t kFirstCorrected = 70000, kEnd = 140000;
  auto feed_feedback = [](LoopMatcher& loop) {
    for (std::uint64_t k = 0; k < kEnd; ++k) loop.feedback(static_cast<std::uint16_t>(k), k * kLoopMs);
  };
  auto feed_corrections = [](LoopMatcher& loop) {
    for (std::uint64_t k = kFirstCorrected; k < kEnd; k += 10) loop.correction(static_cast<std::uint16_t>(k), k * kLoopMs + 60000);
  };
  LoopMatcher one_capture(kLoopMs), sent_first(kLoopMs), received_first(kLoopMs);
  for (std::uint64_t k = 0; k < kEnd; ++k) {
    one_capture.feedback(static_cast<std::uint16_t>(k), k * kLoopMs);
    if (k >= kFirstCorrected && k % 10 == 0) one_capture.correction(static_cast<std::uint16_t>(k), k * kLoopMs + 60000);
  }
  feed_feedback(sent_first);
  feed_corrections(sent_first);
  feed_corrections(received_first);
  feed_feedback(received_first);
  for (const LoopMatcher* loop : {&one_capture, &sent_first, &received_first}) {
    const LoopReport r = loop->report();
    EXPECT_EQ(r.corrections, 7000u);
    EXPECT_EQ(r.matched, 7000u);
    EXPECT_EQ(r.delay_ns.min, 60000u);
    EXPECT_EQ(r.delay_ns.max, 60000u);
  }
}

TEST(WaitingBySid, KeepsAtMostTheBoundAndForgetsTheOldest) {
  WaitingBySid waiting;
  const std::uint64_t first = 1u << 30, last = first + LoopMatcher::kMaxWaitingSids + 9;
  for (std::uint64_t s = first; s <= last; ++s) waiting.put(s, s - first);
  EXPECT_FALSE(waiting.at(first + 9).has_value());
  EXPECT_EQ(waiting.at(first + 10), 10u);
  EXPECT_EQ(waiting.at(last), last - first);
  waiting.erase(last);
  EXPECT_FALSE(waiting.at(last).has_value());
  waiting.forget_below(last);
  EXPECT_FALSE(waiting.at(last - 1).has_value());
  waiting.put(last + 1, 5);  // a late one below the range widens it downwards again
  waiting.put(last - 3, 6);
  EXPECT_EQ(waiting.at(last - 3), 6u);
  EXPECT_EQ(waiting.at(last + 1), 5u);
}

}  // namespace
}  // namespace edgep4
