#pragma once
// Planner workspaces of the service (DESIGN.md: a fixed model, per-thread data): per robot, a free
// list of PlannerContexts. A query borrows one for its duration, so two queries never share a
// workspace; contexts are created on demand, at most one per planning slot and robot, and reused.

#include "decant/kinematics/kinematic_model.hpp"
#include "decant/planners/planner_context.hpp"

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace decant::service_detail {

/// Free lists of planner workspaces by robot.
class ContextPool {
public:
  /// A borrowed workspace, returned to the pool on destruction.
  class Lease {
  public:
    Lease(ContextPool& pool, std::string robot, std::unique_ptr<PlannerContext> context)
        : pool_(&pool), robot_(std::move(robot)), context_(std::move(context)) {}
    Lease(Lease&&) noexcept = default;
    Lease& operator=(Lease&&) = delete;
    ~Lease();
    /// The workspace.
    PlannerContext& operator*() const { return *context_; }
    /// The workspace.
    PlannerContext* operator->() const { return context_.get(); }

  private:
    ContextPool* pool_;
    std::string robot_;
    std::unique_ptr<PlannerContext> context_;
  };

  /// Borrows a workspace for `model`'s robot (named `robot`), creating one when none is free.
  Lease borrow(const std::string& robot, const std::shared_ptr<const KinematicModel>& model);
  /// Workspaces created so far (all robots).
  std::size_t created() const;

private:
  void giveBack(const std::string& robot, std::unique_ptr<PlannerContext> context);

  mutable std::mutex mutex_;
  std::map<std::string, std::vector<std::unique_ptr<PlannerContext>>> free_;
  std::size_t created_ = 0;
};

}  // namespace decant::service_detail
