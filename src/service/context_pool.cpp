#include "context_pool.hpp"

namespace decant::service_detail {

ContextPool::Lease::~Lease() {
  if (pool_ != nullptr && context_) pool_->giveBack(robot_, std::move(context_));
}

ContextPool::Lease ContextPool::borrow(const std::string& robot, const std::shared_ptr<const KinematicModel>& model) {
  {
    std::lock_guard lock(mutex_);
    auto& list = free_[robot];
    if (!list.empty()) {
      std::unique_ptr<PlannerContext> context = std::move(list.back());
      list.pop_back();
      return Lease(*this, robot, std::move(context));
    }
    ++created_;
  }
  // Built outside the lock: a workspace sets up both collision worlds for the robot.
  return Lease(*this, robot, std::make_unique<PlannerContext>(model));
}

std::size_t ContextPool::created() const {
  std::lock_guard lock(mutex_);
  return created_;
}

void ContextPool::giveBack(const std::string& robot, std::unique_ptr<PlannerContext> context) {
  std::lock_guard lock(mutex_);
  free_[robot].push_back(std::move(context));
}

}  // namespace decant::service_detail
