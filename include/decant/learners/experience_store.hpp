#pragma once
// The experience store (seed 001 §7.2: every successful execution stores its situation,
// parameters and score; failures store poison entries, §7.4). SQLite is the embedded default;
// the interface allows a shared server database later.

#include <Eigen/Core>

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace decant {

/// An operator's or the assessment rules' verdict on part of a plan (REFERENCE §1 rules).
struct Assessment {
  std::string stage;   ///< Where it failed or succeeded ("pregrasp", "flow_control", ...).
  std::string reason;  ///< Free text.
  bool bad = false;    ///< True when the stage's parameters are judged bad.
};

/// One stored experience: a plan of one planner in one situation and what came of it.
struct Experience {
  std::int64_t id = 0;              ///< Assigned by the store.
  std::string planner;              ///< Planner id ("grasp", "pour", "path", "regrasp", ...).
  Eigen::VectorXd features;         ///< The situation's feature vector (nearest-situation search, poisoning).
  std::string situation_json = "{}";///< The full situation, for people and re-evaluation.
  Eigen::VectorXd parameters;       ///< The planner's parameters.
  double score = 0.0;               ///< Score at planning time.
  std::string outcome = "success";  ///< "success", "failure" or "planned".
  bool poison = false;              ///< True for a bad example (seed 001 §7.4).
  std::vector<Assessment> assessments;
  std::string robot;                ///< Robot model name.
  std::string container;            ///< Source container model name.
  double time = 0.0;                ///< Seconds since the Unix epoch; 0 means "now" on add.
};

/// Which experiences a search returns.
struct ExperienceQuery {
  std::string planner;           ///< Required.
  Eigen::VectorXd features;      ///< Situation to be near; empty means "newest first, any situation".
  std::size_t limit = 100;       ///< At most this many.
  bool poison = false;           ///< Search poison entries instead of successes.
};

/// Storage of experiences; implementations are safe for one writer and concurrent readers.
class ExperienceStore {
public:
  virtual ~ExperienceStore() = default;
  /// Stores an experience and returns its id; throws InvalidArgument naming a bad field.
  virtual std::int64_t add(const Experience& experience) = 0;
  /// Nearest situations first (feature distance, Euclidean), newest first among equally near; a
  /// feature search sees only the planner's entries with as many features as the query (another
  /// count is another problem shape, e.g. a path for an arm with other joints).
  virtual std::vector<Experience> search(const ExperienceQuery& query) const = 0;
  /// Every poison entry of a planner (for building a PoisonIndex).
  virtual std::vector<Experience> poisonExamples(const std::string& planner) const = 0;
  /// Number of entries (of one planner, or all when empty).
  virtual std::size_t count(const std::string& planner = {}) const = 0;
  /// Writes every entry as one JSON object per line.
  virtual void exportJsonLines(std::ostream& out) const = 0;
  /// Reads JSON lines written by exportJsonLines; returns how many were imported. A bad line
  /// throws Error naming its line number, and nothing of the batch is kept.
  virtual std::size_t importJsonLines(std::istream& in) = 0;
  /// Removes entries older than max_age_seconds (if set) and then the oldest beyond max_count (if set); returns how many.
  virtual std::size_t prune(std::optional<double> max_age_seconds, std::optional<std::size_t> max_count) = 0;
  /// Saves a learner's state (JSON) under a key such as "skill_selection/cup_wide/rice".
  virtual void saveState(const std::string& key, const std::string& json) = 0;
  /// The state saved under key, if any.
  virtual std::optional<std::string> loadState(const std::string& key) const = 0;
};

/// The SQLite store: WAL journal, prepared statements, schema version with migrations, an
/// in-memory nearest-neighbour index per planner kept up to date on add.
class SqliteExperienceStore : public ExperienceStore {
public:
  /// Opens or creates the database file (":memory:" for a private in-memory store); throws Error naming the path.
  explicit SqliteExperienceStore(const std::string& path);
  ~SqliteExperienceStore() override;
  SqliteExperienceStore(const SqliteExperienceStore&) = delete;
  SqliteExperienceStore& operator=(const SqliteExperienceStore&) = delete;

  /// The schema version this build writes.
  static int schemaVersion();

  // The ExperienceStore interface, documented there.
  std::int64_t add(const Experience& experience) override;
  std::vector<Experience> search(const ExperienceQuery& query) const override;
  std::vector<Experience> poisonExamples(const std::string& planner) const override;
  std::size_t count(const std::string& planner = {}) const override;
  void exportJsonLines(std::ostream& out) const override;
  std::size_t importJsonLines(std::istream& in) override;
  std::size_t prune(std::optional<double> max_age_seconds, std::optional<std::size_t> max_count) override;
  void saveState(const std::string& key, const std::string& json) override;
  std::optional<std::string> loadState(const std::string& key) const override;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace decant
