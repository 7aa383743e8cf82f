// IntervalHistory: the fixed ring of gait intervals behind the supervisor's
// stance bounds (median, DESIGN §9.7) and the gait predictor (mean, sd).
#include <gtest/gtest.h>

#include <cmath>

#include "gpt/core/interval_history.hpp"

using gpt::core::IntervalHistory;

TEST(IntervalHistory, KeepsTheLastCapacityValues) {
  IntervalHistory h(3);
  EXPECT_EQ(h.size(), 0);
  EXPECT_EQ(h.mean(), 0.0);
  EXPECT_EQ(h.median(), 0.0);
  for (double x : {1.0, 2.0, 3.0, 10.0, 20.0}) h.push(x);  // 1 and 2 are pushed out
  EXPECT_EQ(h.size(), 3);
  EXPECT_DOUBLE_EQ(h.mean(), (3.0 + 10.0 + 20.0) / 3.0);
  EXPECT_DOUBLE_EQ(h.median(), 10.0);
  h.clear();
  EXPECT_EQ(h.size(), 0);
  h.push(4.0);
  EXPECT_DOUBLE_EQ(h.mean(), 4.0);
  EXPECT_EQ(h.sd(), 0.0);  // one value: no spread
}

TEST(IntervalHistory, MedianOfAnEvenCountIsTheMiddlePairsMean) {
  IntervalHistory h(4);
  for (double x : {0.9, 0.1, 0.5, 0.3}) h.push(x);
  EXPECT_DOUBLE_EQ(h.median(), 0.4);
  h.push(0.2);  // replaces 0.9: {0.2, 0.1, 0.5, 0.3}
  EXPECT_DOUBLE_EQ(h.median(), 0.25);
}

TEST(IntervalHistory, SampleStandardDeviation) {
  IntervalHistory h;
  for (double x : {2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0}) h.push(x);
  EXPECT_EQ(h.size(), 8);
  EXPECT_DOUBLE_EQ(h.mean(), 5.0);
  EXPECT_DOUBLE_EQ(h.sd(), std::sqrt(32.0 / 7.0));
}

TEST(IntervalHistory, CapacityIsClampedToOneToEight) {
  EXPECT_EQ(IntervalHistory(0).capacity(), 1);
  EXPECT_EQ(IntervalHistory(-3).capacity(), 1);
  EXPECT_EQ(IntervalHistory(99).capacity(), IntervalHistory::kMax);
  IntervalHistory one(0);
  one.push(1.0);
  one.push(2.0);
  EXPECT_EQ(one.size(), 1);
  EXPECT_DOUBLE_EQ(one.median(), 2.0);
}
