// The run farm's queue (longest first, each run once) and its model of a many-rank farm.
#include "scenarios/studies/farm/farm_schedule.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

namespace vgdr::scenarios {
namespace {

TEST(LongestFirstQueue, HandsOutEveryRunOnceCostliestFirstTiesInIndexOrder) {
  LongestFirstQueue q({2.0, 5.0, 2.0, 9.0, 0.0});
  std::vector<std::size_t> order;
  while (const auto i = q.next()) order.push_back(*i);
  EXPECT_EQ(order, (std::vector<std::size_t>{3, 1, 0, 2, 4}));
  EXPECT_EQ(q.remaining(), 0u);
  EXPECT_FALSE(q.next().has_value());
}

TEST(LongestFirstQueue, RefusesANonFiniteOrNegativeCostNamingTheRun) {
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(), -1.0}) {
    try {
      LongestFirstQueue q({1.0, bad});
      FAIL() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("run 1"), std::string::npos) << e.what();
    }
  }
}

// By hand: slots A, B free at 0. 4 -> A [0,4], 3 -> B [0,3], 3 -> B [3,6], 2 -> A [4,6], then A and B
// both free at 6: 2 -> [6,8] on each. Makespan 8 s, work
// 16 s, efficiency 16 / (2 x 8) = 1.
TEST(FarmModel, LongestFirstOnTwoSlotsMatchesTheHandSchedule) {
  const FarmModel m = model_farm({2, 3, 4, 2, 3, 2}, 1, 2);
  EXPECT_DOUBLE_EQ(m.makespan_s, 8.0);
  EXPECT_DOUBLE_EQ(m.total_work_s, 16.0);
  EXPECT_DOUBLE_EQ(m.efficiency, 1.0);
  EXPECT_EQ(m.slots, 2u);
  EXPECT_EQ(m.idle_slots, 0u);
}

TEST(FarmModel, MoreSlotsThanRunsLeavesSlotsIdleAndTheLongestRunSetsTheMakespan) {
  const FarmModel m = model_farm({10, 1, 1}, 4, 2);
  EXPECT_DOUBLE_EQ(m.makespan_s, 10.0);
  EXPECT_EQ(m.slots, 8u);
  EXPECT_EQ(m.idle_slots, 5u);
  EXPECT_DOUBLE_EQ(m.efficiency, 12.0 / 80.0);
}

TEST(FarmModel, NoRunsIsAnEmptyFarmAndBadSizesAreRefused) {
  const FarmModel m = model_farm({}, 2, 1);
  EXPECT_EQ(m.makespan_s, 0.0);
  EXPECT_EQ(m.efficiency, 0.0);
  EXPECT_THROW(model_farm({1.0}, 0, 1), std::invalid_argument);
  EXPECT_THROW(model_farm({1.0}, 1, 0), std::invalid_argument);
}

}  // namespace
}  // namespace vgdr::scenarios
