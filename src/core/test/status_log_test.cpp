#include <gtest/gtest.h>

#include "apple/core/log.hpp"
#include "apple/core/status.hpp"

namespace apple {
namespace {

TEST(Status, OkByDefaultAndNamesTheFailure) {
  EXPECT_TRUE(Status::ok().is_ok());
  EXPECT_EQ(Status::ok().to_string(), "ok");
  const Status failed(StatusCode::kNotFound, "no plane within 0.05 m of h_pallet");
  EXPECT_FALSE(failed.is_ok());
  EXPECT_EQ(failed.code(), StatusCode::kNotFound);
  EXPECT_EQ(failed.to_string(), "not_found: no plane within 0.05 m of h_pallet");
}

TEST(Log, MemoryLogKeepsFormattedLines) {
  MemoryLog log;
  log.warn("joint {} near its limit ({:.2f} rad)", 4, 2.0);
  log.info("done");
  ASSERT_EQ(log.lines.size(), 2U);
  EXPECT_EQ(log.lines[0].level, LogLevel::kWarn);
  EXPECT_EQ(log.lines[0].message, "joint 4 near its limit (2.00 rad)");
}

}  // namespace
}  // namespace apple
