// Tests of the job seam in apple/runtime/jobs.hpp. No test asserts a duration: waits on another thread are
// bounded loops whose bound only turns a broken runner into a failure instead of a hang.

#include "apple/runtime/jobs.hpp"

#include "apple/testing/allocation_counter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace apple::runtime {
namespace {

using namespace std::chrono_literals;

// Upper bound of every wait on another thread (100 us steps): far beyond what any job here needs.
constexpr int kWaitSteps = 100'000;

// True once `flag` is set, false when `token` was cancelled or kWaitSteps steps passed without it.
bool wait_for(const std::atomic<bool>& flag, const CancelToken& token = {}) {
  for (int step = 0; step < kWaitSteps && !token.cancelled(); ++step) {
    if (flag.load(std::memory_order_acquire)) return true;
    std::this_thread::sleep_for(100us);
  }
  return false;
}

// A job that runs until cancelled (or the bound passes); records whether it stopped because of its token.
JobFunction until_cancelled(std::atomic<bool>& entered, bool& saw_cancel) {
  return [&entered, &saw_cancel](const CancelToken& token) {
    entered.store(true, std::memory_order_release);
    for (int step = 0; step < kWaitSteps; ++step) {
      if (token.cancelled()) {
        saw_cancel = true;
        return;
      }
      std::this_thread::sleep_for(100us);
    }
  };
}

std::string length_error_of(JobRunner& runner, std::string_view name) {
  try {
    (void)runner.start(name, [](const CancelToken&) {});
  } catch (const std::length_error& e) {
    return e.what();
  }
  return "no std::length_error";
}

// ---------------------------------------------------------------------------------------------------------------
// kDeterministic

TEST(JobRunnerDeterministic, JobRunsOnlyInRunPendingOnTheCallingThread) {
  JobRunner runner(JobMode::kDeterministic);
  EXPECT_EQ(runner.mode(), JobMode::kDeterministic);
  int value = 0;
  std::thread::id job_thread;
  const JobId id = runner.start("set", [&](const CancelToken&) {
    value = 42;
    job_thread = std::this_thread::get_id();
  });
  EXPECT_TRUE(id.valid());
  EXPECT_EQ(runner.poll(id), JobState::kQueued);
  EXPECT_EQ(value, 0);

  EXPECT_EQ(runner.run_pending(), 1);
  EXPECT_EQ(runner.poll(id), JobState::kDone);
  EXPECT_EQ(value, 42);
  EXPECT_EQ(job_thread, std::this_thread::get_id());
  EXPECT_EQ(runner.run_pending(), 0);
}

TEST(JobRunnerDeterministic, JobsRunInStartOrder) {
  JobRunner runner(JobMode::kDeterministic);
  std::vector<int> order;
  for (int i = 0; i < 5; ++i) (void)runner.start("append", [&order, i](const CancelToken&) { order.push_back(i); });
  EXPECT_TRUE(order.empty());
  EXPECT_EQ(runner.run_pending(), 5);
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(JobRunnerDeterministic, JobsStartedByAJobRunInTheSamePass) {
  JobRunner runner(JobMode::kDeterministic);
  std::vector<int> order;
  JobId child;
  (void)runner.start("parent", [&](const CancelToken&) {
    order.push_back(0);
    child = runner.start("child", [&](const CancelToken&) { order.push_back(2); });
  });
  (void)runner.start("sibling", [&](const CancelToken&) { order.push_back(1); });
  EXPECT_EQ(runner.run_pending(), 3);
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(runner.poll(child), JobState::kDone);
}

TEST(JobRunnerDeterministic, CancelledQueuedJobNeverRuns) {
  JobRunner runner(JobMode::kDeterministic);
  bool cancelled_ran = false;
  bool other_ran = false;
  const JobId cancelled = runner.start("cancelled", [&](const CancelToken&) { cancelled_ran = true; });
  const JobId other = runner.start("other", [&](const CancelToken&) { other_ran = true; });
  runner.cancel(cancelled);
  EXPECT_EQ(runner.poll(cancelled), JobState::kCancelled);
  EXPECT_EQ(runner.poll(other), JobState::kQueued);

  EXPECT_EQ(runner.run_pending(), 1);
  EXPECT_FALSE(cancelled_ran);
  EXPECT_TRUE(other_ran);
  EXPECT_EQ(runner.poll(cancelled), JobState::kCancelled);
  EXPECT_EQ(runner.poll(other), JobState::kDone);
}

TEST(JobRunnerDeterministic, CancelAndReleaseEndsAQueuedJobUnrunAndFreesItsSlot) {
  JobRunner runner(JobMode::kDeterministic, 1);
  bool ran = false;
  const JobId id = runner.start("queued", [&](const CancelToken&) { ran = true; });
  runner.cancel_and_release(id);
  EXPECT_FALSE(ran);
  EXPECT_EQ(runner.poll(id), JobState::kNone);
  // The one slot is free again.
  const JobId next = runner.start("next", [&](const CancelToken&) { ran = true; });
  EXPECT_EQ(runner.wait(next), JobState::kDone);
  EXPECT_TRUE(ran);
}

TEST(JobRunnerDeterministic, CancelWhileRunningReachesTheTokenAndEndsCancelled) {
  JobRunner runner(JobMode::kDeterministic);
  JobId self;
  bool token_before = true;
  bool token_after = false;
  self = runner.start("self_cancel", [&](const CancelToken& token) {
    token_before = token.cancelled();
    runner.cancel(self);
    token_after = token.cancelled();
  });
  EXPECT_EQ(runner.run_pending(), 1);
  EXPECT_FALSE(token_before);
  EXPECT_TRUE(token_after);
  EXPECT_EQ(runner.poll(self), JobState::kCancelled);
}

TEST(JobRunnerDeterministic, CancellingADoneJobDoesNothing) {
  JobRunner runner(JobMode::kDeterministic);
  const JobId id = runner.start("done", [](const CancelToken&) {});
  EXPECT_EQ(runner.run_pending(), 1);
  runner.cancel(id);
  EXPECT_EQ(runner.poll(id), JobState::kDone);
}

TEST(JobRunnerDeterministic, ReleaseFreesTheSlotAndAStaleIdPollsNone) {
  JobRunner runner(JobMode::kDeterministic, 1);
  const JobId first = runner.start("first", [](const CancelToken&) {});
  EXPECT_EQ(runner.run_pending(), 1);
  runner.release(first);
  EXPECT_EQ(runner.poll(first), JobState::kNone);

  bool second_ran = false;
  const JobId second = runner.start("second", [&](const CancelToken&) { second_ran = true; });
  EXPECT_EQ(second.slot, first.slot);  // capacity 1: the slot was reused
  EXPECT_NE(second, first);
  EXPECT_EQ(runner.poll(first), JobState::kNone);
  EXPECT_EQ(runner.poll(second), JobState::kQueued);

  // The stale id must not reach the job now in its slot.
  runner.cancel(first);
  EXPECT_EQ(runner.run_pending(), 1);
  EXPECT_TRUE(second_ran);
  runner.release(first);
  EXPECT_EQ(runner.poll(second), JobState::kDone);
  EXPECT_EQ(runner.poll(first), JobState::kNone);
}

TEST(JobRunnerDeterministic, ReleaseOfAnUnfinishedJobDoesNothing) {
  JobRunner runner(JobMode::kDeterministic, 1);
  bool ran = false;
  const JobId id = runner.start("queued", [&](const CancelToken&) { ran = true; });
  runner.release(id);
  EXPECT_EQ(runner.poll(id), JobState::kQueued);
  EXPECT_EQ(runner.run_pending(), 1);
  EXPECT_TRUE(ran);
  EXPECT_EQ(runner.poll(id), JobState::kDone);
}

TEST(JobRunnerDeterministic, CapacityExhaustionThrowsUntilAJobIsReleased) {
  JobRunner runner(JobMode::kDeterministic, 2);
  EXPECT_EQ(runner.capacity(), 2);
  const JobId a = runner.start("a", [](const CancelToken&) {});
  (void)runner.start("b", [](const CancelToken&) {});
  const std::string message = length_error_of(runner, "third");
  EXPECT_NE(message.find("\"third\""), std::string::npos) << message;
  EXPECT_NE(message.find("all 2 job slots"), std::string::npos) << message;

  // Done but unreleased jobs still hold their slots.
  EXPECT_EQ(runner.run_pending(), 2);
  EXPECT_NE(length_error_of(runner, "third").find("all 2 job slots"), std::string::npos);
  runner.release(a);
  EXPECT_NO_THROW((void)runner.start("third", [](const CancelToken&) {}));
}

TEST(JobRunnerDeterministic, InvalidAndUnknownIdsPollNone) {
  JobRunner runner(JobMode::kDeterministic, 2);
  EXPECT_FALSE(JobId{}.valid());
  EXPECT_EQ(runner.poll(JobId{}), JobState::kNone);
  EXPECT_EQ(runner.poll(JobId{.slot = 0, .generation = 1}), JobState::kNone);  // a slot never used
  EXPECT_EQ(runner.poll(JobId{.slot = 7, .generation = 1}), JobState::kNone);  // past the capacity
  runner.cancel(JobId{.slot = 7, .generation = 1});
  runner.release(JobId{.slot = 7, .generation = 1});
}

TEST(JobRunnerDeterministic, RejectsBadCapacityAndEmptyFunction) {
  EXPECT_THROW(JobRunner(JobMode::kDeterministic, 0), std::invalid_argument);
  JobRunner runner(JobMode::kDeterministic);
  EXPECT_THROW((void)runner.start("empty", JobFunction{}), std::invalid_argument);
}

TEST(JobRunnerDeterministic, WaitRunsThePendingJobs) {
  JobRunner runner(JobMode::kDeterministic);
  int value = 0;
  const JobId id = runner.start("set", [&](const CancelToken&) { value = 7; });
  EXPECT_EQ(runner.wait(id), JobState::kDone);
  EXPECT_EQ(value, 7);
}

TEST(JobRunnerDeterministic, TimingsListTheJobsThatRanInFinishOrder) {
  JobRunner runner(JobMode::kDeterministic);
  (void)runner.start("alpha", [](const CancelToken&) {});
  runner.cancel(runner.start("never", [](const CancelToken&) {}));
  JobId self;
  self = runner.start("gamma", [&](const CancelToken&) { runner.cancel(self); });
  EXPECT_EQ(runner.run_pending(), 2);
  const std::vector<JobTiming> timings = runner.timings();
  ASSERT_EQ(timings.size(), 2u);
  EXPECT_EQ(timings[0].name, "alpha");
  EXPECT_FALSE(timings[0].cancelled);
  EXPECT_GE(timings[0].wall_s, 0.0);
  EXPECT_EQ(timings[1].name, "gamma");
  EXPECT_TRUE(timings[1].cancelled);
}

TEST(JobRunnerDeterministic, PollCancelAndReleaseAllocateNothing) {
  // What the control tick calls: poll every tick, cancel and release once.
  JobRunner runner(JobMode::kDeterministic);
  const JobId id = runner.start("test", [](const CancelToken&) {});
  const std::int64_t before = apple::testing::allocation_count();
  for (int tick = 0; tick < 100; ++tick) EXPECT_EQ(runner.poll(id), JobState::kQueued);
  runner.cancel(id);
  EXPECT_EQ(runner.poll(id), JobState::kCancelled);
  runner.release(id);
  EXPECT_EQ(runner.poll(id), JobState::kNone);
  EXPECT_EQ(apple::testing::allocation_count(), before);
}

TEST(JobRunnerDeterministic, ToStringNamesEveryState) {
  EXPECT_STREQ(to_string(JobState::kNone), "none");
  EXPECT_STREQ(to_string(JobState::kQueued), "queued");
  EXPECT_STREQ(to_string(JobState::kRunning), "running");
  EXPECT_STREQ(to_string(JobState::kDone), "done");
  EXPECT_STREQ(to_string(JobState::kCancelled), "cancelled");
}

TEST(CancelToken, DefaultTokenIsNeverCancelled) { EXPECT_FALSE(CancelToken{}.cancelled()); }

// ---------------------------------------------------------------------------------------------------------------
// kThreaded

TEST(JobRunnerThreaded, JobRunsOnAnotherThreadAndItsResultsAreVisibleAfterDone) {
  std::thread::id job_thread;
  std::vector<double> result;
  JobRunner runner(JobMode::kThreaded);
  EXPECT_EQ(runner.mode(), JobMode::kThreaded);
  EXPECT_EQ(runner.run_pending(), 0);
  const JobId id = runner.start("probe", [&](const CancelToken&) {
    job_thread = std::this_thread::get_id();
    result.assign(1000, 2.5);
  });
  EXPECT_EQ(runner.wait(id), JobState::kDone);
  EXPECT_NE(job_thread, std::thread::id{});
  EXPECT_NE(job_thread, std::this_thread::get_id());
  EXPECT_EQ(result, std::vector<double>(1000, 2.5));
}

TEST(JobRunnerThreaded, PollsQueuedOrRunningUntilDoneAndLaterJobsWait) {
  // Declared before the runner, whose destructor joins the jobs that use them.
  std::atomic<bool> entered{false};
  std::atomic<bool> gate{false};
  bool second_ran = false;
  JobRunner runner(JobMode::kThreaded);
  const JobId first = runner.start("gated", [&](const CancelToken& token) {
    entered.store(true, std::memory_order_release);
    (void)wait_for(gate, token);
  });
  const JobState initial = runner.poll(first);
  EXPECT_TRUE(initial == JobState::kQueued || initial == JobState::kRunning) << to_string(initial);
  const JobId second = runner.start("second", [&](const CancelToken&) { second_ran = true; });

  ASSERT_TRUE(wait_for(entered));
  EXPECT_EQ(runner.poll(first), JobState::kRunning);
  EXPECT_EQ(runner.poll(second), JobState::kQueued);  // one worker: it waits for the gated job
  gate.store(true, std::memory_order_release);

  EXPECT_EQ(runner.wait(first), JobState::kDone);
  EXPECT_EQ(runner.wait(second), JobState::kDone);
  EXPECT_TRUE(second_ran);
  runner.release(first);
  EXPECT_EQ(runner.poll(first), JobState::kNone);
}

TEST(JobRunnerThreaded, CancelStopsARunningJob) {
  std::atomic<bool> entered{false};
  bool saw_cancel = false;
  JobRunner runner(JobMode::kThreaded);
  const JobId id = runner.start("long", until_cancelled(entered, saw_cancel));
  ASSERT_TRUE(wait_for(entered));
  EXPECT_EQ(runner.poll(id), JobState::kRunning);
  runner.cancel(id);
  EXPECT_EQ(runner.wait(id), JobState::kCancelled);
  EXPECT_TRUE(saw_cancel);
  const std::vector<JobTiming> timings = runner.timings();
  ASSERT_EQ(timings.size(), 1u);
  EXPECT_EQ(timings[0].name, "long");
  EXPECT_TRUE(timings[0].cancelled);
}

TEST(JobRunnerThreaded, CancelledQueuedJobNeverRunsAndItsWaitDoesNotWaitForTheRunningJob) {
  std::atomic<bool> entered{false};
  std::atomic<bool> gate{false};
  bool queued_ran = false;
  JobRunner runner(JobMode::kThreaded);
  const JobId running = runner.start("gated", [&](const CancelToken& token) {
    entered.store(true, std::memory_order_release);
    (void)wait_for(gate, token);
  });
  const JobId queued = runner.start("queued", [&](const CancelToken&) { queued_ran = true; });
  ASSERT_TRUE(wait_for(entered));
  runner.cancel(queued);
  EXPECT_EQ(runner.poll(queued), JobState::kCancelled);
  EXPECT_EQ(runner.wait(queued), JobState::kCancelled);
  EXPECT_EQ(runner.poll(running), JobState::kRunning);  // the gate is still closed
  gate.store(true, std::memory_order_release);
  EXPECT_EQ(runner.wait(running), JobState::kDone);
  EXPECT_FALSE(queued_ran);
  ASSERT_EQ(runner.timings().size(), 1u);
  EXPECT_EQ(runner.timings()[0].name, "gated");
}

TEST(JobRunnerThreaded, JobsRunInStartOrderOnOneWorker) {
  constexpr int kJobs = 64;
  std::vector<int> order;  // touched only by the worker until the last job is done
  std::vector<std::thread::id> threads;
  JobRunner runner(JobMode::kThreaded, kJobs);
  std::vector<JobId> ids;
  for (int i = 0; i < kJobs; ++i) {
    ids.push_back(runner.start("append", [&order, &threads, i](const CancelToken&) {
      order.push_back(i);
      threads.push_back(std::this_thread::get_id());
    }));
  }
  for (const JobId id : ids) EXPECT_EQ(runner.wait(id), JobState::kDone);
  std::vector<int> expected(kJobs);
  std::iota(expected.begin(), expected.end(), 0);
  EXPECT_EQ(order, expected);
  ASSERT_EQ(threads.size(), static_cast<std::size_t>(kJobs));
  EXPECT_TRUE(std::all_of(threads.begin(), threads.end(), [&](std::thread::id t) { return t == threads[0]; }));
}

TEST(JobRunnerThreaded, TimingsReportEveryFinishedJobWithItsName) {
  JobRunner runner(JobMode::kThreaded);
  const std::vector<std::string_view> names{"rehearsal", "lattice", "map_update"};
  std::vector<JobId> ids;
  for (const std::string_view name : names) {
    ids.push_back(runner.start(name, [](const CancelToken&) { std::this_thread::sleep_for(1ms); }));
  }
  for (const JobId id : ids) EXPECT_EQ(runner.wait(id), JobState::kDone);
  const std::vector<JobTiming> timings = runner.timings();
  ASSERT_EQ(timings.size(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(timings[i].name, names[i]);
    EXPECT_FALSE(timings[i].cancelled);
    EXPECT_GT(timings[i].wall_s, 0.0);
  }
}

TEST(JobRunnerThreaded, DestructorCancelsTheRunningJobAndSkipsQueuedOnes) {
  std::atomic<bool> entered{false};
  bool saw_cancel = false;
  bool queued_ran = false;
  {
    JobRunner runner(JobMode::kThreaded);
    (void)runner.start("long", until_cancelled(entered, saw_cancel));
    (void)runner.start("queued", [&](const CancelToken&) { queued_ran = true; });
    ASSERT_TRUE(wait_for(entered));
  }  // joins the worker: what the jobs wrote is visible now
  EXPECT_TRUE(saw_cancel);
  EXPECT_FALSE(queued_ran);
}

// The control tick's use, compressed: start jobs into every free slot, poll all of them, cancel some at
// random, read the results of the done ones through poll alone (no wait, whose mutex would hide a missing
// acquire), release, repeat. Every tenth job runs until cancelled, so cancels of running jobs always happen.
TEST(JobRunnerThreaded, StressPollCancelReleaseFromTheTickThread) {
  constexpr int kJobs = 400;
  constexpr int kCapacity = 8;
  constexpr std::uint32_t kSeed = 20240611;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  std::mt19937 rng(kSeed);

  struct Record {
    std::uint64_t output = 0;  // written by the job, read after it polls kDone
    bool ran = false;
    bool until_cancelled = false;
    bool cancel_on_first_poll = false;
    bool polled = false;
  };
  std::vector<Record> records(kJobs);
  const auto expected_output = [](int i) {
    std::uint64_t sum = 0;
    for (std::uint64_t k = 0; k < 2000; ++k) sum += (static_cast<std::uint64_t>(i) * k) % 7;
    return sum;
  };

  JobRunner runner(JobMode::kThreaded, kCapacity);
  struct Live {
    int index;
    JobId id;
  };
  std::vector<Live> live;
  int next = 0;
  int finished = 0;
  int done = 0;
  int cancelled = 0;
  while (finished < kJobs) {
    while (next < kJobs && live.size() < static_cast<std::size_t>(kCapacity)) {
      Record& record = records[next];
      record.until_cancelled = next % 10 == 0;
      record.cancel_on_first_poll = record.until_cancelled || rng() % 4 == 0;
      const int i = next;
      live.push_back({i, runner.start("stress", [&record, i](const CancelToken& token) {
                        record.ran = true;
                        if (record.until_cancelled) {
                          for (int step = 0; step < kWaitSteps && !token.cancelled(); ++step) {
                            std::this_thread::sleep_for(100us);
                          }
                          return;
                        }
                        std::uint64_t sum = 0;
                        for (std::uint64_t k = 0; k < 2000; ++k) {
                          if (token.cancelled()) return;
                          sum += (static_cast<std::uint64_t>(i) * k) % 7;
                        }
                        record.output = sum;
                      })});
      ++next;
    }
    for (auto it = live.begin(); it != live.end();) {
      Record& record = records[it->index];
      const JobState state = runner.poll(it->id);
      if (state == JobState::kQueued || state == JobState::kRunning) {
        if (!record.polled && record.cancel_on_first_poll) runner.cancel(it->id);
        record.polled = true;
        ++it;
        continue;
      }
      ASSERT_TRUE(state == JobState::kDone || state == JobState::kCancelled) << to_string(state);
      if (state == JobState::kDone) {
        ++done;
        EXPECT_TRUE(record.ran) << it->index;
        EXPECT_FALSE(record.until_cancelled) << it->index;
        EXPECT_EQ(record.output, expected_output(it->index)) << it->index;
      } else {
        ++cancelled;
      }
      runner.cancel(it->id);  // a finished job: no effect
      EXPECT_EQ(runner.poll(it->id), state);
      runner.release(it->id);
      EXPECT_EQ(runner.poll(it->id), JobState::kNone);
      it = live.erase(it);
      ++finished;
    }
    std::this_thread::yield();
  }
  EXPECT_EQ(done + cancelled, kJobs);
  EXPECT_GE(cancelled, kJobs / 10);

  // Every job that ran is timed exactly once; the ones cancelled while queued are not.
  const std::vector<JobTiming> timings = runner.timings();
  const auto ran = std::count_if(records.begin(), records.end(), [](const Record& r) { return r.ran; });
  EXPECT_EQ(static_cast<std::ptrdiff_t>(timings.size()), ran);
  const auto timed_cancelled = std::count_if(timings.begin(), timings.end(), [](const JobTiming& t) { return t.cancelled; });
  EXPECT_EQ(static_cast<std::ptrdiff_t>(timings.size()) - timed_cancelled, done);
  EXPECT_TRUE(std::all_of(timings.begin(), timings.end(), [](const JobTiming& t) { return t.name == "stress"; }));
}

}  // namespace
}  // namespace apple::runtime
