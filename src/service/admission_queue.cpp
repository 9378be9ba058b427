#include "admission_queue.hpp"

#include "decant/core/error.hpp"

#include <algorithm>

namespace decant::service_detail {

namespace {

/// How often a waiter looks at its cancellation flag. A grant and the deadline wake it at once;
/// only noticing a cancel while queued waits for this. Each waiter sleeps on its own condition,
/// so sixteen queued requests do not wake the planning threads thousands of times a second.
constexpr std::chrono::milliseconds kCancelPoll{20};

}  // namespace

AdmissionQueue::AdmissionQueue(int slots) : slots_(slots) {
  require(slots > 0, "slots", "must be positive");
}

AdmissionQueue::Slot::~Slot() {
  if (queue_ != nullptr) queue_->release();
}

AdmissionQueue::Slot& AdmissionQueue::Slot::operator=(Slot&& other) noexcept {
  if (this != &other) {
    if (queue_ != nullptr) queue_->release();
    queue_ = other.queue_;
    other.queue_ = nullptr;
  }
  return *this;
}

AdmissionQueue::Slot AdmissionQueue::acquire(std::optional<std::chrono::steady_clock::time_point> deadline,
                                             const std::atomic<bool>* cancel) {
  std::unique_lock lock(mutex_);
  if (waiters_.empty() && busy_ < slots_) {
    ++busy_;
    return Slot(this);
  }
  Waiter self;
  waiters_.push_back(&self);
  while (!self.granted) {
    const bool cancelled = cancel != nullptr && cancel->load(std::memory_order_relaxed);
    const auto now = std::chrono::steady_clock::now();
    if (cancelled || (deadline && now >= *deadline)) {
      waiters_.erase(std::find(waiters_.begin(), waiters_.end(), &self));
      return Slot();
    }
    auto until = now + kCancelPoll;
    if (deadline) until = std::min(until, *deadline);
    self.wake.wait_until(lock, until);
  }
  return Slot(this);
}

void AdmissionQueue::release() {
  std::lock_guard lock(mutex_);
  if (!waiters_.empty()) {
    // Hand the slot straight to the longest waiter: busy_ stays.
    Waiter* next = waiters_.front();
    waiters_.pop_front();
    next->granted = true;
    next->wake.notify_one();
  } else {
    --busy_;
  }
}

int AdmissionQueue::busy() const {
  std::lock_guard lock(mutex_);
  return busy_;
}

int AdmissionQueue::waiting() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(waiters_.size());
}

}  // namespace decant::service_detail
