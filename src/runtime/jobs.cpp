#include "apple/runtime/jobs.hpp"

#include <fmt/core.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>

namespace apple::runtime {
namespace {

using detail::kCancelRequestedBit;

static_assert(std::atomic<std::uint64_t>::is_always_lock_free, "poll, cancel and release must be lock-free");

constexpr std::uint64_t kStateMask = 0xff;

constexpr std::uint64_t pack(std::uint32_t generation, JobState state) {
  return (std::uint64_t{generation} << 32) | static_cast<std::uint64_t>(state);
}
constexpr std::uint32_t generation_of(std::uint64_t word) { return static_cast<std::uint32_t>(word >> 32); }
constexpr JobState state_of(std::uint64_t word) { return static_cast<JobState>(word & kStateMask); }
// Generation 0 is reserved for the invalid JobId{}.
constexpr std::uint32_t next_generation(std::uint32_t generation) {
  return generation == std::numeric_limits<std::uint32_t>::max() ? 1 : generation + 1;
}

std::uint32_t checked_capacity(int capacity) {
  if (capacity < 1) throw std::invalid_argument(fmt::format("JobRunner: capacity must be >= 1, got {}", capacity));
  return static_cast<std::uint32_t>(capacity);
}

}  // namespace

// Transitions of `word`, each one atomic step, so an id never observes another generation's state:
//   start    (g, kNone)    -> (g, kQueued)                     under shared_->mutex, the only writer of a free slot
//   cancel   (g, kQueued)  -> (g, kCancelled)
//            (g, kRunning) -> (g, kRunning | cancel bit)
//   run_job  (g, kQueued)  -> (g, kRunning) -> (g, kDone or kCancelled, by the cancel bit)   release order
//   release  (g, kDone or kCancelled) -> (g + 1, kNone)                                     acq_rel
// `name` and `work` are written by start() and read by run_job() after it pops the id, both under
// shared_->mutex. run_job() empties `work` before publishing the final state, and start() reuses a slot only
// after observing kNone (acquire), so the two never touch `work` concurrently. A job cancelled while
// queued keeps its function until start() reuses the slot or the runner is destroyed.
struct JobRunner::Shared {
  mutable std::mutex mutex;  // guards queue, timings and stopping; never held while a job runs
  std::condition_variable queued;    // the worker waits for the queue or stopping
  std::condition_variable finished;  // wait() waits for a job's final state
  std::deque<JobId> queue;           // may hold ids of jobs cancelled while queued; run_job skips them
  std::vector<JobTiming> timings;
  bool stopping = false;
  std::thread worker;
};

struct JobRunner::Slot {
  std::atomic<std::uint64_t> word{pack(1, JobState::kNone)};
  std::string_view name;
  JobFunction work;
};

const char* to_string(JobState state) {
  switch (state) {
    case JobState::kNone: return "none";
    case JobState::kQueued: return "queued";
    case JobState::kRunning: return "running";
    case JobState::kDone: return "done";
    case JobState::kCancelled: return "cancelled";
  }
  return "unknown";
}

JobRunner::JobRunner(JobMode mode, int capacity)
    : mode_(mode),
      capacity_(checked_capacity(capacity)),
      slots_(std::make_unique<Slot[]>(capacity_)),
      shared_(std::make_unique<Shared>()) {
  if (mode_ == JobMode::kThreaded) shared_->worker = std::thread([this] { worker_loop(); });
}

JobRunner::~JobRunner() {
  for (std::uint32_t i = 0; i < capacity_; ++i) {
    cancel(JobId{i, generation_of(slots_[i].word.load(std::memory_order_relaxed))});
  }
  if (shared_->worker.joinable()) {
    {
      std::lock_guard lock(shared_->mutex);
      shared_->stopping = true;
    }
    shared_->queued.notify_one();
    shared_->worker.join();
  }
}

JobId JobRunner::start(std::string_view name, JobFunction work) {
  if (!work) throw std::invalid_argument(fmt::format("JobRunner::start(\"{}\"): empty job function", name));
  {
    std::lock_guard lock(shared_->mutex);
    for (std::uint32_t i = 0; i < capacity_; ++i) {
      Slot& slot = slots_[i];
      const std::uint64_t word = slot.word.load(std::memory_order_acquire);
      if (state_of(word) != JobState::kNone) continue;
      const JobId id{i, generation_of(word)};
      slot.name = name;
      slot.work = std::move(work);
      shared_->queue.push_back(id);
      slot.word.store(pack(id.generation, JobState::kQueued), std::memory_order_release);
      shared_->queued.notify_one();
      return id;
    }
  }
  throw std::length_error(fmt::format(
      "JobRunner::start(\"{}\"): all {} job slots hold unreleased jobs; release() each job after reading its results",
      name, capacity_));
}

JobState JobRunner::poll(JobId id) const {
  if (!id.valid() || id.slot >= capacity_) return JobState::kNone;
  // Acquire: pairs with run_job's release of the final state, so the job's results are visible.
  const std::uint64_t word = slots_[id.slot].word.load(std::memory_order_acquire);
  return generation_of(word) == id.generation ? state_of(word) : JobState::kNone;
}

void JobRunner::cancel(JobId id) {
  if (!id.valid() || id.slot >= capacity_) return;
  std::atomic<std::uint64_t>& word = slots_[id.slot].word;
  std::uint64_t current = word.load(std::memory_order_relaxed);
  for (;;) {
    if (generation_of(current) != id.generation) return;
    std::uint64_t next = 0;
    switch (state_of(current)) {
      case JobState::kQueued: next = pack(id.generation, JobState::kCancelled); break;
      case JobState::kRunning: next = current | kCancelRequestedBit; break;
      default: return;
    }
    if (next == current) return;
    // Relaxed: a cancel request publishes no data; the retry sees whatever the worker wrote.
    if (word.compare_exchange_weak(current, next, std::memory_order_relaxed)) return;
  }
}

void JobRunner::release(JobId id) {
  if (!id.valid() || id.slot >= capacity_) return;
  std::atomic<std::uint64_t>& word = slots_[id.slot].word;
  std::uint64_t current = word.load(std::memory_order_relaxed);
  const JobState state = state_of(current);
  if (generation_of(current) != id.generation || (state != JobState::kDone && state != JobState::kCancelled)) return;
  // A final state changes only here, so a failed exchange means another thread released it first.
  word.compare_exchange_strong(current, pack(next_generation(id.generation), JobState::kNone),
                               std::memory_order_acq_rel, std::memory_order_relaxed);
}

int JobRunner::run_pending() {
  if (mode_ != JobMode::kDeterministic) return 0;
  int ran = 0;
  for (;;) {
    JobId id;
    {
      std::lock_guard lock(shared_->mutex);
      if (shared_->queue.empty()) return ran;
      id = shared_->queue.front();
      shared_->queue.pop_front();
    }
    if (run_job(id)) ++ran;
  }
}

JobState JobRunner::wait(JobId id) {
  if (mode_ == JobMode::kDeterministic) {
    run_pending();
    return poll(id);
  }
  JobState state = JobState::kNone;
  std::unique_lock lock(shared_->mutex);
  shared_->finished.wait(lock, [&] {
    state = poll(id);
    return state != JobState::kQueued && state != JobState::kRunning;
  });
  return state;
}

void JobRunner::cancel_and_release(JobId id) {
  cancel(id);
  (void)wait(id);
  release(id);
}

std::vector<JobTiming> JobRunner::timings() const {
  std::lock_guard lock(shared_->mutex);
  return shared_->timings;
}

void JobRunner::worker_loop() {
  std::unique_lock lock(shared_->mutex);
  for (;;) {
    shared_->queued.wait(lock, [this] { return shared_->stopping || !shared_->queue.empty(); });
    if (shared_->stopping) return;
    const JobId id = shared_->queue.front();
    shared_->queue.pop_front();
    lock.unlock();
    const bool ran = run_job(id);
    lock.lock();
    // A job cancelled while queued reached its final state without run_job: wake its waiters, under the
    // lock so a waiter that has just seen kQueued is already asleep.
    if (!ran) shared_->finished.notify_all();
  }
}

bool JobRunner::run_job(JobId id) noexcept {
  Slot& slot = slots_[id.slot];
  std::uint64_t expected = pack(id.generation, JobState::kQueued);
  if (!slot.word.compare_exchange_strong(expected, pack(id.generation, JobState::kRunning), std::memory_order_acquire,
                                         std::memory_order_relaxed)) {
    return false;  // cancelled while queued, perhaps released and reused since
  }
  const std::string_view name = slot.name;
  const auto started = std::chrono::steady_clock::now();
  slot.work(CancelToken(&slot.word));
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  slot.work = nullptr;  // frees what the job captured now, not when the slot is reused
  {
    // Under shared_->mutex so the timing is listed once the final state is visible, and wait() misses no wake-up.
    std::lock_guard lock(shared_->mutex);
    std::uint64_t current = slot.word.load(std::memory_order_relaxed);
    JobState final_state = JobState::kDone;
    do {
      final_state = (current & kCancelRequestedBit) != 0 ? JobState::kCancelled : JobState::kDone;
    } while (!slot.word.compare_exchange_weak(current, pack(id.generation, final_state), std::memory_order_release,
                                              std::memory_order_relaxed));
    shared_->timings.push_back(JobTiming{.name = name, .wall_s = wall_s, .cancelled = final_state == JobState::kCancelled});
  }
  shared_->finished.notify_all();
  return true;
}

}  // namespace apple::runtime
