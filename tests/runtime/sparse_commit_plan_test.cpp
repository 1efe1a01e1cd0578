// The sparse back end's commit planning (runtime/src/sparse_commit_plan.h), without a GPU: which driver pages a
// package page lies in, reference counts as pages come and go, and the bytes a set of pages commits.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "runtime/src/sparse_commit_plan.h"
#include "vxp/formats/error.h"

using namespace vxp;
using C = SparseCommitPlan::Coordinate;

// Package pages of 4^3 block texels (16^3 cells) in driver pages of 16x16x16 texels (64 KiB of RGBA32UI): 64
// package pages a driver page.
TEST(SparseCommitPlan, ManyPackagePagesShareADriverPageUntilTheLastGoes) {
  SparseCommitPlan plan({128, 128, 128}, {16, 16, 16}, {4, 4, 4}, 16);
  EXPECT_EQ(plan.driver_page_bytes(), 65536u);
  EXPECT_EQ(plan.driver_pages_of({0, 0, 0}), (std::vector<C>{{0, 0, 0}}));
  EXPECT_EQ(plan.driver_pages_of({7, 3, 4}), (std::vector<C>{{1, 0, 1}}));
  EXPECT_EQ(plan.hold({0, 0, 0}), (std::vector<C>{{0, 0, 0}})) << "the first page commits its driver page";
  EXPECT_TRUE(plan.hold({3, 3, 3}).empty()) << "a second page of the same driver page commits nothing";
  EXPECT_EQ(plan.hold({4, 0, 0}), (std::vector<C>{{1, 0, 0}}));
  EXPECT_EQ(plan.committed_pages(), 2u);
  EXPECT_EQ(plan.committed_bytes(), 2u * 65536);
  EXPECT_TRUE(plan.release({0, 0, 0}).empty()) << "another page still holds it";
  EXPECT_EQ(plan.release({3, 3, 3}), (std::vector<C>{{0, 0, 0}}));
  EXPECT_EQ(plan.committed_pages(), 1u);
  EXPECT_THROW(plan.release({3, 3, 3}), Error) << "not held";
}

// A package page larger than a driver page (32^3 cells: 8^3 texels, driver pages of 8x8x4) spans several, and
// a page held twice must be released twice.
TEST(SparseCommitPlan, APackagePageSpansSeveralDriverPagesAndCountsTwiceWhenHeldTwice) {
  SparseCommitPlan plan({64, 64, 64}, {8, 8, 4}, {8, 8, 8}, 16);
  EXPECT_EQ(plan.driver_pages_of({1, 2, 3}), (std::vector<C>{{1, 2, 6}, {1, 2, 7}}));
  EXPECT_EQ(plan.hold({1, 2, 3}).size(), 2u);
  EXPECT_TRUE(plan.hold({1, 2, 3}).empty());
  EXPECT_TRUE(plan.release({1, 2, 3}).empty());
  EXPECT_EQ(plan.release({1, 2, 3}).size(), 2u);
  EXPECT_EQ(plan.committed_pages(), 0u);
  EXPECT_TRUE(plan.driver_pages_of({8, 0, 0}).empty()) << "outside the texture";
}

// Random holds and releases against a count kept independently: what is committed is always the set of driver
// pages some held page lies in, and bytes_for plans exactly that.
TEST(SparseCommitPlan, RandomHoldsAndReleasesCommitExactlyTheDriverPagesOfTheHeldPages) {
  SparseCommitPlan plan({64, 32, 32}, {16, 8, 8}, {4, 4, 4}, 16);
  std::mt19937 random(3);
  std::uniform_int_distribution<std::uint32_t> x(0, 15), yz(0, 7);
  std::multiset<C> held;
  std::set<C> committed;
  for (int step = 0; step < 2000; ++step) {
    if (held.empty() || random() % 3 != 0) {
      const C page{x(random), yz(random), yz(random)};
      for (const C& d : plan.hold(page)) EXPECT_TRUE(committed.insert(d).second) << "committed twice";
      held.insert(page);
    } else {
      auto it = held.begin();
      std::advance(it, random() % held.size());
      const C page = *it;
      held.erase(it);
      for (const C& d : plan.release(page)) EXPECT_EQ(committed.erase(d), 1u) << "decommitted what was not";
    }
    std::set<C> expected;
    for (const C& p : held) expected.insert({p[0] * 4 / 16, p[1] * 4 / 8, p[2] * 4 / 8});
    ASSERT_EQ(committed, expected) << "step " << step;
    ASSERT_EQ(plan.committed_pages(), expected.size());
  }
  const std::vector<C> some{{0, 0, 0}, {1, 1, 1}, {15, 7, 7}};
  EXPECT_EQ(plan.bytes_for(some), 2u * plan.driver_page_bytes());
}

TEST(SparseCommitPlan, ATextureThatIsNotWholeDriverPagesIsAUsageError) {
  EXPECT_THROW(SparseCommitPlan({100, 64, 64}, {16, 16, 16}, {4, 4, 4}, 16), Error);
  EXPECT_THROW(SparseCommitPlan({64, 64, 64}, {16, 16, 16}, {0, 4, 4}, 16), Error);
}
