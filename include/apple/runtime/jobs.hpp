#pragma once
// JobRunner: the job seam between a real-time control tick (500 Hz - 1 kHz) and slow deliberation (a
// kinematic rehearsal of a pick cycle, a lattice planner, map updates, particle-filter resampling).
// The runtime library owns every thread of the code base: nothing else creates one. A tick starts a
// job, polls it on later ticks while it holds the robot safe, reads its results once it polls kDone,
// then releases it; it may cancel it at any time.
//
// A job is a function that writes its results into storage its creator owns (captured by reference)
// and checks its CancelToken at its loop heads. Everything the function wrote before returning is
// visible to the thread that polls kDone; until then the creator must neither touch that storage nor
// let it die (destroying the runner first is safe: it joins). Expected failures (no path, infeasible) go into the job's
// result struct; the function must not throw: an escaping exception calls std::terminate.
//
// kThreaded runs jobs on one worker thread; kDeterministic runs them on the loop's thread between two
// ticks, so seeded simulations and tests are reproducible and a job started on tick k is done on k+1.

#include <atomic>
#include <compare>
#include <cstdint>
#include <functional>
#include <memory>
#include <string_view>
#include <vector>

namespace apple::runtime {

enum class JobMode : std::uint8_t {
  kThreaded,       ///< one worker thread owned by the JobRunner runs jobs in start order
  kDeterministic,  ///< nothing runs until run_pending(), which runs every queued job on the caller's thread
};

enum class JobState : std::uint8_t {
  kNone,       ///< unknown or expired id (never started, or released)
  kQueued,     ///< waiting for the worker (or for run_pending())
  kRunning,    ///< its function is executing
  kDone,       ///< its function returned without a cancel request; its results are visible
  kCancelled,  ///< cancelled while queued (it never ran) or while running (its function has returned)
};

/// "none", "queued", "running", "done", "cancelled".
[[nodiscard]] const char* to_string(JobState state);

namespace detail {
// A slot's state word: (generation << 32) | kCancelRequestedBit | JobState.
inline constexpr std::uint64_t kCancelRequestedBit = std::uint64_t{1} << 8;
}  // namespace detail

/// What a job function checks at its loop heads to stop early. Valid only during that call of the function
/// (it reads the job's slot, which a later job reuses). Thread-safe, lock-free, allocation-free.
class CancelToken {
 public:
  /// A token that is never cancelled: for calling a job function directly, outside a JobRunner.
  CancelToken() = default;

  /// True once JobRunner::cancel (or the runner's destructor) asked this job to stop.
  [[nodiscard]] bool cancelled() const noexcept {
    // Relaxed: the flag publishes no data, and the job only needs to see it eventually.
    return word_ != nullptr && (word_->load(std::memory_order_relaxed) & detail::kCancelRequestedBit) != 0;
  }

 private:
  friend class JobRunner;
  explicit CancelToken(const std::atomic<std::uint64_t>* word) : word_(word) {}
  const std::atomic<std::uint64_t>* word_ = nullptr;
};

using JobFunction = std::function<void(const CancelToken&)>;

/// Names one job: its slot and the slot's generation when the job was started, so an id kept after
/// release() polls kNone even when the slot runs a newer job. JobId{} is invalid and polls kNone.
struct JobId {
  std::uint32_t slot = 0;
  std::uint32_t generation = 0;

  [[nodiscard]] bool valid() const { return generation != 0; }
  friend auto operator<=>(const JobId&, const JobId&) = default;
};

/// One finished job, for reports ("rehearsal: median 0.12 s, max 0.3 s").
struct JobTiming {
  std::string_view name;   ///< the name given to start(): a string literal or other static string
  double wall_s = 0.0;     ///< wall time of its function, s (steady clock)
  bool cancelled = false;  ///< it ended kCancelled (a cancel request arrived while it ran)
};

/// Runs jobs off the control tick. Slots are allocated once at construction; a job's state lives in
/// one atomic word per slot, so poll, cancel and release never lock, never wait and never allocate.
/// start() and the worker share a mutex that the worker never holds while a job runs.
class JobRunner {
 public:
  /// `capacity`: how many jobs may be started and not yet released at once. Throws
  /// std::invalid_argument when it is below 1. kThreaded starts the worker thread here.
  explicit JobRunner(JobMode mode, int capacity = 16);
  /// Cancels every queued and running job, waits for the running one's function to return and joins
  /// the worker. Returns as soon as the running job honours its token.
  ~JobRunner();
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;
  JobRunner(JobRunner&&) = delete;
  JobRunner& operator=(JobRunner&&) = delete;

  /// The mode and capacity given at construction. Thread-safe.
  [[nodiscard]] JobMode mode() const { return mode_; }
  [[nodiscard]] int capacity() const { return static_cast<int>(capacity_); }

  /// Queues `work` under `name` (a string literal: it is kept as a string_view) and returns its id,
  /// which polls kQueued. Never waits for a running job; may allocate (the std::function, the queue).
  /// Throws std::length_error naming `name` and the capacity when every slot holds an unreleased job,
  /// std::invalid_argument when `work` is empty. Thread-safe.
  [[nodiscard]] JobId start(std::string_view name, JobFunction work);

  /// The state of job `id`; kNone for an invalid, unknown or released id. After kDone (or kCancelled)
  /// everything the job's function wrote is visible to the calling thread. Lock-free, allocation-free,
  /// thread-safe: callable from the control tick.
  [[nodiscard]] JobState poll(JobId id) const;

  /// Asks job `id` to stop: a queued job never runs and polls kCancelled at once; a running job sees
  /// its token cancelled and polls kCancelled when its function returns. Does nothing for a done,
  /// cancelled, unknown or released job. Lock-free, allocation-free, thread-safe.
  void cancel(JobId id);

  /// Frees the slot of a finished (kDone or kCancelled) job after the caller has read its results;
  /// `id` then polls kNone. Does nothing for a queued or running job (cancel it, wait for kCancelled,
  /// then release) or an unknown id. Lock-free, allocation-free, thread-safe.
  void release(JobId id);

  /// kDeterministic: runs every queued job to completion on the calling thread in start order (jobs
  /// they start included) and returns how many ran; cancelled ones are skipped. kThreaded: returns 0.
  /// Called by the loop's one thread between two control ticks (two concurrent calls would run jobs in
  /// parallel, out of start order).
  int run_pending();

  /// Blocks until job `id` is kDone or kCancelled and returns its state (kNone for an unknown id); in
  /// kDeterministic mode it runs the pending jobs first. For tests and shutdown, never for a tick;
  /// never from inside a job. When another thread cancels a queued job, a wait on it returns once the
  /// worker reaches that job in the queue. Thread-safe.
  JobState wait(JobId id);

  /// cancel, wait and release in one: for the owner of job `id` going away or starting over, whose
  /// storage the job may still be writing. Blocks like wait(): never from a tick that must not wait.
  void cancel_and_release(JobId id);

  /// Every job that ran, in finish order since construction (a job cancelled while queued never ran
  /// and is not listed; the list grows by one entry per job). A snapshot copy; thread-safe; allocates.
  [[nodiscard]] std::vector<JobTiming> timings() const;

 private:
  struct Slot;

  void worker_loop();
  // Runs the queued job `id` unless it was cancelled or superseded; true when it ran.
  bool run_job(JobId id) noexcept;

  const JobMode mode_;
  const std::uint32_t capacity_;
  std::unique_ptr<Slot[]> slots_;  // (capacity_)
  // The queue, its mutex and condition variables, the timings and the worker thread, in jobs.cpp so
  // that the skills including this header do not include <thread> and <mutex>.
  struct Shared;
  std::unique_ptr<Shared> shared_;
};

}  // namespace apple::runtime
