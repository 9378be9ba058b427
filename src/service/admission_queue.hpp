#pragma once
// The planning slots of the service: at most `slots` queries plan at once and the others wait in
// arrival order (a queue of waiters, each handed a slot directly by the one releasing it, so no
// request starves and latencies stay even), giving up when their deadline passes or their client
// cancels.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>

namespace decant::service_detail {

/// A first-come, first-served counting gate.
class AdmissionQueue {
public:
  /// A gate with `slots` (> 0) places.
  explicit AdmissionQueue(int slots);

  /// A held slot; released on destruction.
  class Slot {
  public:
    Slot() = default;
    Slot(Slot&& other) noexcept : queue_(other.queue_) { other.queue_ = nullptr; }
    Slot& operator=(Slot&& other) noexcept;
    ~Slot();
    /// True when a slot is held.
    explicit operator bool() const { return queue_ != nullptr; }

  private:
    friend class AdmissionQueue;
    explicit Slot(AdmissionQueue* queue) : queue_(queue) {}
    AdmissionQueue* queue_ = nullptr;
  };

  /// Waits for a slot in arrival order; an empty Slot when the deadline passed or `cancel` was
  /// raised first (checked every few milliseconds).
  Slot acquire(std::optional<std::chrono::steady_clock::time_point> deadline, const std::atomic<bool>* cancel);
  /// Queries planning now.
  int busy() const;
  /// Queries waiting now.
  int waiting() const;
  /// The number of slots.
  int slots() const { return slots_; }

private:
  /// A queued request with its own wake-up, so that a release wakes only the one it grants.
  struct Waiter {
    bool granted = false;
    std::condition_variable wake;
  };
  void release();

  const int slots_;
  mutable std::mutex mutex_;
  int busy_ = 0;                  ///< Slots held (granted waiters included).
  std::deque<Waiter*> waiters_;   ///< In arrival order.
};

}  // namespace decant::service_detail
