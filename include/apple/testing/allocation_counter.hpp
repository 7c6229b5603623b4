#pragma once
// Counts calls of the global operator new in a test binary that links apple_test_support, so a
// test can prove that a control tick allocates nothing:
//   const auto before = apple::testing::allocation_count();
//   tick(...);
//   EXPECT_EQ(apple::testing::allocation_count(), before);

#include <cstdint>

namespace apple::testing {

[[nodiscard]] std::int64_t allocation_count();

}  // namespace apple::testing
