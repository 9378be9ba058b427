#include "decant/core/error.hpp"

#include <gtest/gtest.h>

namespace decant {
namespace {

TEST(InvalidArgument, MessageNamesArgumentAndReason) {
  const InvalidArgument e("q", "expected 7 values, got 6");
  EXPECT_STREQ(e.what(), "argument 'q': expected 7 values, got 6");
  EXPECT_EQ(e.argument(), "q");
}

TEST(Require, ThrowsOnlyWhenConditionFails) {
  EXPECT_NO_THROW(require(true, "x", "never"));
  EXPECT_THROW(require(false, "x", "always"), InvalidArgument);
}

}  // namespace
}  // namespace decant
