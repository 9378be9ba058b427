// The SQLite experience store (issue 3 §4; seed 001 §7.2 and §7.4): WAL journal, cached prepared
// statements, a schema version (PRAGMA user_version) with migrations, one writer and concurrent
// readers, and an in-memory k-d tree per (planner, poison) for nearest-situation search.
//
// Durability: journal_mode=WAL with synchronous=NORMAL. A transaction whose COMMIT returned is in
// the WAL file, so it survives the process being killed (the crash-safety test); a power loss or
// an OS crash may lose the last few commits, never corrupt the file. Experiences are learning data,
// so that trade buys commits without an fsync each.
//
// Threads: one writer connection behind a mutex (add, import, prune, saveState), and a pool of
// reader connections, one leased to each reading call, so readers never wait for the writer (WAL
// readers see the last commit). A private store (":memory:" or "") has a single connection that
// readers share under the writer's mutex. The indexes are guarded by a shared_mutex; lock order
// is writer mutex, then index mutex. Other processes use their own connections; busy_timeout
// covers their write locks.
//
// Index freshness: every index remembers the largest experience id it has seen (`synced`). A
// search reads the table's AUTOINCREMENT counter and first loads the rows above `synced`, so
// adds by other connections or processes are picked up incrementally; ids are never reused. Rows
// another process pruned are noticed when a search fails to fetch them: that index is dropped and
// reloaded.
//
// JSON lines: one object per entry with every field; numbers in the shortest form that reads back
// to the same double. Import parses and checks every line before one transaction inserts them all;
// it assigns new ids in line order (exported ids are not kept), so an export imported into a fresh
// store reproduces even the ids.

#include "decant/learners/experience_store.hpp"

#include "feature_index.hpp"

#include "decant/core/error.hpp"
#include "decant/core/json.hpp"
#include "decant/core/logging.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <istream>
#include <limits>
#include <map>
#include <mutex>
#include <ostream>
#include <shared_mutex>
#include <unordered_map>
#include <utility>

namespace decant {

namespace {

/// How long a connection waits for another connection's lock before SQLITE_BUSY [ms].
constexpr int kBusyTimeoutMs = 10000;
/// Idle reader connections kept open for reuse; more are closed when returned.
constexpr std::size_t kMaxIdleReaders = 8;
/// Searches retried after finding rows another process deleted, before giving up on them.
constexpr int kSearchAttempts = 4;
/// Bytes per stored double (little-endian IEEE 754).
constexpr std::size_t kBytesPerDouble = 8;

/// Schema migrations: entry i takes a database from user_version i to i + 1.
constexpr const char* kMigrations[] = {
    // 0 -> 1: the first schema.
    R"sql(
CREATE TABLE experiences (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  planner TEXT NOT NULL,
  poison INTEGER NOT NULL,
  features BLOB NOT NULL,
  situation_json TEXT NOT NULL,
  parameters BLOB NOT NULL,
  score REAL NOT NULL,
  outcome TEXT NOT NULL,
  robot TEXT NOT NULL,
  container TEXT NOT NULL,
  time REAL NOT NULL);
CREATE INDEX experiences_by_planner ON experiences(planner, poison, time);
CREATE INDEX experiences_by_time ON experiences(time);
CREATE TABLE assessments (
  experience_id INTEGER NOT NULL REFERENCES experiences(id) ON DELETE CASCADE,
  position INTEGER NOT NULL,
  stage TEXT NOT NULL,
  reason TEXT NOT NULL,
  bad INTEGER NOT NULL,
  PRIMARY KEY (experience_id, position));
CREATE TABLE learner_state (
  key TEXT PRIMARY KEY,
  json TEXT NOT NULL,
  updated REAL NOT NULL);
)sql",
};
constexpr int kSchemaVersion = static_cast<int>(std::size(kMigrations));

// Statements, cached per connection by their text.
constexpr const char* kBeginWrite = "BEGIN IMMEDIATE";
constexpr const char* kBeginRead = "BEGIN";
constexpr const char* kCommit = "COMMIT";
constexpr const char* kRollback = "ROLLBACK";
constexpr const char* kUserVersion = "PRAGMA user_version";
constexpr const char* kInsertExperience =
    "INSERT INTO experiences (planner, poison, features, situation_json, parameters, score, outcome, robot, "
    "container, time) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)";
constexpr const char* kInsertAssessment =
    "INSERT INTO assessments (experience_id, position, stage, reason, bad) VALUES (?1, ?2, ?3, ?4, ?5)";
constexpr const char* kSelectById =
    "SELECT id, planner, poison, features, situation_json, parameters, score, outcome, robot, container, time "
    "FROM experiences WHERE id = ?1";
constexpr const char* kSelectAll =
    "SELECT id, planner, poison, features, situation_json, parameters, score, outcome, robot, container, time "
    "FROM experiences ORDER BY id";
constexpr const char* kSelectAssessments =
    "SELECT stage, reason, bad FROM assessments WHERE experience_id = ?1 ORDER BY position";
constexpr const char* kNewestIds =
    "SELECT id FROM experiences WHERE planner = ?1 AND poison = ?2 ORDER BY time DESC, id DESC LIMIT ?3";
constexpr const char* kLastId = "SELECT seq FROM sqlite_sequence WHERE name = 'experiences'";
// The first load of an index goes through the planner index; later catch-ups scan the id range
// only ('+' keeps SQLite from using the planner index for them). ?5 is the features blob's size.
constexpr const char* kLoadIndex =
    "SELECT id, time, features FROM experiences WHERE planner = ?1 AND poison = ?2 AND id > ?3 AND id <= ?4 "
    "AND length(features) = ?5";
constexpr const char* kCatchUpIndex =
    "SELECT id, time, features FROM experiences WHERE id > ?3 AND id <= ?4 AND +planner = ?1 AND +poison = ?2 "
    "AND length(features) = ?5";
constexpr const char* kCountAll = "SELECT count(*) FROM experiences";
constexpr const char* kCountPlanner = "SELECT count(*) FROM experiences WHERE planner = ?1";
constexpr const char* kPruneAge = "DELETE FROM experiences WHERE time < ?1";
constexpr const char* kPruneCount =
    "DELETE FROM experiences WHERE id IN "
    "(SELECT id FROM experiences ORDER BY time DESC, id DESC LIMIT -1 OFFSET ?1)";
constexpr const char* kUpsertState =
    "INSERT INTO learner_state (key, json, updated) VALUES (?1, ?2, ?3) "
    "ON CONFLICT (key) DO UPDATE SET json = excluded.json, updated = excluded.updated";
constexpr const char* kSelectState = "SELECT json FROM learner_state WHERE key = ?1";

/// Seconds since the Unix epoch.
double nowSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

/// A vector as little-endian IEEE 754 doubles (exact, independent of the host's byte order).
std::string encodeVector(const Eigen::VectorXd& v) {
  std::string bytes(static_cast<std::size_t>(v.size()) * kBytesPerDouble, '\0');
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const auto bits = std::bit_cast<std::uint64_t>(v[i]);
    for (std::size_t b = 0; b < kBytesPerDouble; ++b)
      bytes[static_cast<std::size_t>(i) * kBytesPerDouble + b] = static_cast<char>((bits >> (8 * b)) & 0xFF);
  }
  return bytes;
}

/// Decodes count doubles written by encodeVector into out.
void decodeDoubles(const unsigned char* bytes, std::size_t count, double* out) {
  for (std::size_t i = 0; i < count; ++i) {
    std::uint64_t bits = 0;
    for (std::size_t b = 0; b < kBytesPerDouble; ++b)
      bits |= static_cast<std::uint64_t>(bytes[i * kBytesPerDouble + b]) << (8 * b);
    out[i] = std::bit_cast<double>(bits);
  }
}

/// Throws InvalidArgument("name[i]") at the first non-finite entry.
void requireFinite(const Eigen::VectorXd& v, const std::string& name) {
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      throw InvalidArgument(name + "[" + std::to_string(i) + "]", "is not finite (" + std::to_string(v[i]) + ")");
}

/// The argument checks of add() (and of every imported line), naming fields under `name`.
void validateExperience(const Experience& e, const std::string& name) {
  if (e.planner.empty()) throw InvalidArgument(name + ".planner", "is empty");
  requireFinite(e.features, name + ".features");
  requireFinite(e.parameters, name + ".parameters");
  if (!std::isfinite(e.score)) throw InvalidArgument(name + ".score", "is not finite");
  if (!std::isfinite(e.time) || e.time < 0.0)
    throw InvalidArgument(name + ".time", "must be finite and >= 0 (0 means now)");
}

/// The argument checks of search().
void validateQuery(const ExperienceQuery& q) {
  if (q.planner.empty()) throw InvalidArgument("query.planner", "is empty");
  requireFinite(q.features, "query.features");
}

// ---------------------------------------------------------------------------------------------
// SQLite RAII

struct StatementDeleter {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};
using StatementPtr = std::unique_ptr<sqlite3_stmt, StatementDeleter>;

/// One open connection with its cache of prepared statements; used by one thread at a time.
class Connection {
public:
  /// Opens path with the given sqlite3_open_v2 flags; throws Error naming the path.
  Connection(const std::string& path, int flags) : path_(path) {
    const int code = sqlite3_open_v2(path.c_str(), &db_, flags | SQLITE_OPEN_NOMUTEX, nullptr);
    if (code != SQLITE_OK) {
      const std::string message = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(code);
      sqlite3_close(db_);
      db_ = nullptr;
      throw Error("experience store '" + path_ + "': cannot open: " + message);
    }
    sqlite3_extended_result_codes(db_, 1);
    sqlite3_busy_timeout(db_, kBusyTimeoutMs);
  }
  ~Connection() {
    statements_.clear();
    sqlite3_close(db_);
  }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  sqlite3* handle() const { return db_; }
  const std::string& path() const { return path_; }

  /// The prepared statement for sql, prepared on first use.
  sqlite3_stmt* statement(const char* sql) {
    auto it = statements_.find(sql);
    if (it != statements_.end()) return it->second.get();
    sqlite3_stmt* raw = nullptr;
    const int code = sqlite3_prepare_v3(db_, sql, -1, SQLITE_PREPARE_PERSISTENT, &raw, nullptr);
    if (code != SQLITE_OK) fail(std::string("cannot prepare \"") + sql + "\"", code);
    return statements_.emplace(sql, StatementPtr(raw)).first->second.get();
  }

  /// Runs one or more statements without results (DDL, pragmas).
  void execute(const char* sql) {
    char* message = nullptr;
    const int code = sqlite3_exec(db_, sql, nullptr, nullptr, &message);
    if (code != SQLITE_OK) {
      const std::string text = message ? message : sqlite3_errstr(code);
      sqlite3_free(message);
      throw Error("experience store '" + path_ + "': " + text);
    }
  }

  /// Throws Error naming the path, the action and SQLite's message.
  [[noreturn]] void fail(const std::string& action, int code) const {
    std::string message = sqlite3_errmsg(db_);
    if ((code & 0xFF) == SQLITE_BUSY)
      message += " (the database stayed locked for " + std::to_string(kBusyTimeoutMs) + " ms)";
    throw Error("experience store '" + path_ + "': " + action + ": " + message);
  }

private:
  sqlite3* db_ = nullptr;
  std::string path_;
  std::unordered_map<std::string, StatementPtr> statements_;
};

/// One use of a cached statement: bind, step, read columns; resets it when done so that no read
/// transaction stays open.
class Query {
public:
  Query(Connection& connection, const char* sql)
      : connection_(connection), sql_(sql), stmt_(connection.statement(sql)) {}
  ~Query() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  Query(const Query&) = delete;
  Query& operator=(const Query&) = delete;

  Query& bind(int index, std::int64_t value) { return check(sqlite3_bind_int64(stmt_, index, value)); }
  Query& bind(int index, double value) { return check(sqlite3_bind_double(stmt_, index, value)); }
  Query& bind(int index, bool value) { return check(sqlite3_bind_int(stmt_, index, value ? 1 : 0)); }
  Query& bind(int index, const std::string& value) {
    return check(sqlite3_bind_text64(stmt_, index, value.data(), value.size(), SQLITE_TRANSIENT, SQLITE_UTF8));
  }
  Query& bindVector(int index, const Eigen::VectorXd& value) {
    const std::string bytes = encodeVector(value);
    // A zero-length blob must not be bound as NULL (the column is NOT NULL).
    if (bytes.empty()) return check(sqlite3_bind_zeroblob(stmt_, index, 0));
    return check(sqlite3_bind_blob64(stmt_, index, bytes.data(), bytes.size(), SQLITE_TRANSIENT));
  }

  /// Steps once: true when a row is ready, false when done; throws on an error.
  bool step() {
    const int code = sqlite3_step(stmt_);
    if (code == SQLITE_ROW) return true;
    if (code == SQLITE_DONE) return false;
    connection_.fail(std::string("\"") + sql_ + "\" failed", code);
  }
  /// Steps to completion (a statement without results).
  void run() {
    while (step()) {
    }
  }

  std::int64_t integer(int column) const { return sqlite3_column_int64(stmt_, column); }
  double real(int column) const { return sqlite3_column_double(stmt_, column); }
  std::string text(int column) const {
    const auto* data = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, column));
    return data ? std::string(data, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column))) : std::string();
  }
  /// The column's blob as raw bytes (valid until the next step) and its length.
  std::pair<const unsigned char*, std::size_t> blob(int column) const {
    const auto* data = static_cast<const unsigned char*>(sqlite3_column_blob(stmt_, column));
    return {data, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, column))};
  }
  /// The column's blob decoded as a vector; throws Error if its length is no multiple of 8.
  Eigen::VectorXd vector(int column, const char* name) const {
    const auto [data, bytes] = blob(column);
    if (bytes % kBytesPerDouble != 0)
      throw Error("experience store '" + connection_.path() + "': corrupt " + name + " blob of " +
                  std::to_string(bytes) + " bytes");
    Eigen::VectorXd v(static_cast<Eigen::Index>(bytes / kBytesPerDouble));
    if (v.size() > 0) decodeDoubles(data, bytes / kBytesPerDouble, v.data());
    return v;
  }

private:
  Query& check(int code) {
    if (code != SQLITE_OK) connection_.fail(std::string("cannot bind a value of \"") + sql_ + "\"", code);
    return *this;
  }

  Connection& connection_;
  const char* sql_;
  sqlite3_stmt* stmt_;
};

/// A transaction rolled back unless committed.
class Transaction {
public:
  /// Begins a write transaction (BEGIN IMMEDIATE: takes the write lock now, waiting up to
  /// busy_timeout) or a read transaction (a consistent snapshot).
  Transaction(Connection& connection, bool write) : connection_(connection) {
    Query(connection_, write ? kBeginWrite : kBeginRead).run();
  }
  ~Transaction() {
    if (open_) {
      // Never throws: a failed rollback leaves SQLite to roll back when the connection closes.
      sqlite3_stmt* stmt = nullptr;
      try {
        stmt = connection_.statement(kRollback);
      } catch (const Error&) {
        return;
      }
      sqlite3_step(stmt);
      sqlite3_reset(stmt);
    }
  }
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;

  void commit() {
    Query(connection_, kCommit).run();
    open_ = false;
  }

private:
  Connection& connection_;
  bool open_ = true;
};

int userVersion(Connection& connection) {
  Query query(connection, kUserVersion);
  return query.step() ? static_cast<int>(query.integer(0)) : 0;
}

void refuseNewer(const Connection& connection, int version) {
  if (version > kSchemaVersion)
    throw Error("experience store '" + connection.path() + "': schema version " + std::to_string(version) +
                " is newer than this build's " + std::to_string(kSchemaVersion) + "; open it with a newer decant");
}

/// Brings the schema to kSchemaVersion in one write transaction (safe against a concurrent opener).
void migrate(Connection& connection) {
  Transaction transaction(connection, true);
  const int version = userVersion(connection);
  refuseNewer(connection, version);
  if (version < 0)
    throw Error("experience store '" + connection.path() + "': negative schema version " + std::to_string(version));
  if (version == kSchemaVersion) return;
  for (int step = version; step < kSchemaVersion; ++step) {
    try {
      connection.execute(kMigrations[step]);
    } catch (const Error& error) {
      throw Error(std::string(error.what()) + " (migrating the schema from version " + std::to_string(step) + " to " +
                  std::to_string(step + 1) + "; is this a decant experience store?)");
    }
  }
  connection.execute(("PRAGMA user_version = " + std::to_string(kSchemaVersion)).c_str());
  transaction.commit();
}

/// Reads the row of a kSelectById / kSelectAll query, without assessments.
Experience readRow(const Query& q) {
  Experience e;
  e.id = q.integer(0);
  e.planner = q.text(1);
  e.poison = q.integer(2) != 0;
  e.features = q.vector(3, "features");
  e.situation_json = q.text(4);
  e.parameters = q.vector(5, "parameters");
  e.score = q.real(6);
  e.outcome = q.text(7);
  e.robot = q.text(8);
  e.container = q.text(9);
  e.time = q.real(10);
  return e;
}

std::vector<Assessment> readAssessments(Connection& connection, std::int64_t id) {
  std::vector<Assessment> out;
  Query q(connection, kSelectAssessments);
  q.bind(1, id);
  while (q.step()) out.push_back(Assessment{q.text(0), q.text(1), q.integer(2) != 0});
  return out;
}

/// The full row of id, or nothing if it is gone.
std::optional<Experience> fetch(Connection& connection, std::int64_t id) {
  std::optional<Experience> e;
  {
    Query q(connection, kSelectById);
    q.bind(1, id);
    if (!q.step()) return e;
    e = readRow(q);
  }
  e->assessments = readAssessments(connection, id);
  return e;
}

std::int64_t lastId(Connection& connection) {
  Query q(connection, kLastId);
  return q.step() ? q.integer(0) : 0;
}

/// One line of an export.
std::string toJsonLine(const Experience& e) {
  const auto vector = [](JsonWriter& w, const Eigen::VectorXd& v) {
    w.numbers(v.data(), static_cast<std::size_t>(v.size()));
  };
  JsonWriter w;
  w.beginObject().key("id").integer(e.id).key("planner").string(e.planner).key("poison").boolean(e.poison);
  vector(w.key("features"), e.features);
  w.key("situation_json").string(e.situation_json);
  vector(w.key("parameters"), e.parameters);
  w.key("score").number(e.score).key("outcome").string(e.outcome).key("assessments").beginArray();
  for (const Assessment& a : e.assessments)
    w.beginObject().key("stage").string(a.stage).key("reason").string(a.reason).key("bad").boolean(a.bad).endObject();
  w.endArray().key("robot").string(e.robot).key("container").string(e.container).key("time").number(e.time);
  return w.endObject().take();
}

Eigen::VectorXd vectorField(const JsonValue& o, const char* key) {
  const std::vector<double> numbers = jsonNumbers(*jsonField(o, key, JsonValue::Kind::Array), key);
  return Eigen::Map<const Eigen::VectorXd>(numbers.data(), static_cast<Eigen::Index>(numbers.size()));
}

/// An experience from one exported line (its id is not kept: the store assigns new ones).
Experience fromJsonLine(const std::string& line) {
  const JsonValue o = parseJson(line);
  if (o.kind != JsonValue::Kind::Object) throw Error("expected a JSON object");
  Experience e;
  e.planner = jsonField(o, "planner", JsonValue::Kind::String, true)->text;
  e.features = vectorField(o, "features");
  e.parameters = vectorField(o, "parameters");
  e.score = jsonField(o, "score", JsonValue::Kind::Number, true)->number;
  if (const auto* v = jsonField(o, "poison", JsonValue::Kind::Bool, false)) e.poison = v->boolean;
  if (const auto* v = jsonField(o, "situation_json", JsonValue::Kind::String, false)) e.situation_json = v->text;
  if (const auto* v = jsonField(o, "outcome", JsonValue::Kind::String, false)) e.outcome = v->text;
  if (const auto* v = jsonField(o, "robot", JsonValue::Kind::String, false)) e.robot = v->text;
  if (const auto* v = jsonField(o, "container", JsonValue::Kind::String, false)) e.container = v->text;
  if (const auto* v = jsonField(o, "time", JsonValue::Kind::Number, false)) e.time = v->number;
  if (const auto* list = jsonField(o, "assessments", JsonValue::Kind::Array, false)) {
    for (const JsonValue& item : list->items) {
      if (item.kind != JsonValue::Kind::Object) throw Error("field 'assessments' must hold objects");
      Assessment a;
      if (const auto* v = jsonField(item, "stage", JsonValue::Kind::String, false)) a.stage = v->text;
      if (const auto* v = jsonField(item, "reason", JsonValue::Kind::String, false)) a.reason = v->text;
      if (const auto* v = jsonField(item, "bad", JsonValue::Kind::Bool, false)) a.bad = v->boolean;
      e.assessments.push_back(std::move(a));
    }
  }
  return e;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

struct SqliteExperienceStore::Impl {
  /// The nearest-neighbour index of one (planner, poison, feature count) and how far it has read the table.
  struct PlannerIndex {
    std::optional<detail::FeatureIndex> points;  // absent until the first entry
    std::int64_t synced = 0;                     // every id <= synced of this key is in points
  };
  /// A planner's entries with another feature count describe another problem shape (a path for
  /// an arm with other joints): they are kept apart and are never one another's neighbours.
  struct Key {
    std::string planner;  ///< Planner id.
    bool poison = false;  ///< Poison entries or successes.
    int dimension = 0;    ///< Number of features.
    bool operator<(const Key& o) const {
      return std::tie(planner, poison, dimension) < std::tie(o.planner, o.poison, o.dimension);
    }
  };

  /// A connection for reading, held for one call.
  class Lease {
  public:
    explicit Lease(Impl& impl) : impl_(impl) {
      if (!impl_.shared_file) {
        lock_ = std::unique_lock(impl_.write_mutex);
        connection_ = &impl_.writer;
        return;
      }
      {
        std::lock_guard pool(impl_.pool_mutex);
        if (!impl_.idle.empty()) {
          owned_ = std::move(impl_.idle.back());
          impl_.idle.pop_back();
        }
      }
      if (!owned_) owned_ = std::make_unique<Connection>(impl_.file, SQLITE_OPEN_READWRITE);
      connection_ = owned_.get();
    }
    ~Lease() {
      if (!owned_) return;
      std::lock_guard pool(impl_.pool_mutex);
      if (impl_.idle.size() < kMaxIdleReaders) impl_.idle.push_back(std::move(owned_));
    }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Connection& operator*() const { return *connection_; }

  private:
    Impl& impl_;
    std::unique_lock<std::mutex> lock_;
    std::unique_ptr<Connection> owned_;
    Connection* connection_ = nullptr;
  };

  explicit Impl(const std::string& path_in)
      : path(path_in),
        shared_file(!path_in.empty() && path_in != ":memory:"),
        writer(path_in, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) {
    if (sqlite3_threadsafe() == 0)
      throw Error("experience store '" + path + "': this SQLite library was built without thread support");
    const int version = userVersion(writer);
    refuseNewer(writer, version);
    if (shared_file) {
      Query mode(writer, "PRAGMA journal_mode = WAL");
      if (!mode.step() || mode.text(0) != "wal")
        decant::log(LogLevel::Warn, "experience store '" + path +
                                        "': the file system refused the WAL journal; readers will wait for writers");
    }
    writer.execute("PRAGMA synchronous = NORMAL; PRAGMA foreign_keys = ON;");
    if (version < kSchemaVersion) migrate(writer);
    if (shared_file) {
      const char* name = sqlite3_db_filename(writer.handle(), "main");
      file = name && *name ? name : path;  // absolute, so readers open the same file whatever the cwd
    }
  }

  /// Inserts e (already validated) inside the caller's write transaction; returns its id and time.
  std::pair<std::int64_t, double> insert(const Experience& e) {
    const double time = e.time == 0.0 ? nowSeconds() : e.time;
    {
      Query q(writer, kInsertExperience);
      q.bind(1, e.planner).bind(2, e.poison).bindVector(3, e.features).bind(4, e.situation_json);
      q.bindVector(5, e.parameters).bind(6, e.score).bind(7, e.outcome).bind(8, e.robot);
      q.bind(9, e.container).bind(10, time);
      q.run();
    }
    const std::int64_t id = sqlite3_last_insert_rowid(writer.handle());
    for (std::size_t i = 0; i < e.assessments.size(); ++i) {
      const Assessment& a = e.assessments[i];
      Query q(writer, kInsertAssessment);
      q.bind(1, id).bind(2, static_cast<std::int64_t>(i)).bind(3, a.stage).bind(4, a.reason).bind(5, a.bad);
      q.run();
    }
    return {id, time};
  }

  /// After this process committed id: indexes that had seen everything before it take it directly.
  void noteAdded(std::int64_t id, const Experience& e, double time) {
    std::unique_lock lock(index_mutex);
    for (auto& [key, index] : indexes) {
      if (index.synced != id - 1) continue;  // behind: the next search catches up from the table
      index.synced = id;
      if (key.planner != e.planner || key.poison != e.poison || key.dimension != e.features.size()) continue;
      if (!index.points) index.points.emplace(key.dimension);
      index.points->add(id, time, e.features.data());
      index.points->settle();
    }
  }

  /// Loads the rows of key with ids in (index.synced, upto]; the caller holds index_mutex exclusively.
  void catchUp(Connection& connection, const Key& key, PlannerIndex& index, std::int64_t upto) {
    Query q(connection, index.synced == 0 ? kLoadIndex : kCatchUpIndex);
    q.bind(1, key.planner).bind(2, key.poison).bind(3, index.synced).bind(4, upto);
    q.bind(5, static_cast<std::int64_t>(key.dimension) * static_cast<std::int64_t>(kBytesPerDouble));
    std::vector<double> buffer;
    while (q.step()) {
      const auto [data, bytes] = q.blob(2);
      if (bytes != static_cast<std::size_t>(key.dimension) * kBytesPerDouble)  // the query selects by length
        throw Error("experience store '" + path + "': corrupt features blob of experience " +
                    std::to_string(q.integer(0)));
      if (!index.points) index.points.emplace(key.dimension);
      buffer.resize(static_cast<std::size_t>(key.dimension));
      if (key.dimension > 0) decodeDoubles(data, buffer.size(), buffer.data());
      index.points->add(q.integer(0), q.real(1), buffer.data());
    }
    if (index.points) index.points->settle();
    index.synced = upto;
  }

  /// Ids of the nearest entries of key to features, bringing the index up to date first.
  std::vector<std::int64_t> nearestIds(Connection& connection, const Key& key, const Eigen::VectorXd& features,
                                       std::size_t limit) {
    const std::int64_t last = lastId(connection);
    const auto answer = [&](const PlannerIndex& index) {
      std::vector<std::int64_t> ids;
      if (!index.points || index.points->size() == 0) return ids;
      for (const detail::FeatureHit& hit : index.points->nearest(features.data(), limit)) ids.push_back(hit.id);
      return ids;
    };
    {
      std::shared_lock lock(index_mutex);
      const auto it = indexes.find(key);
      if (it != indexes.end() && it->second.synced >= last) return answer(it->second);
    }
    std::unique_lock lock(index_mutex);
    PlannerIndex& index = indexes[key];
    if (index.synced < last) {
      try {
        catchUp(connection, key, index, last);
      } catch (...) {
        indexes.erase(key);  // half loaded: start over next time
        throw;
      }
    }
    return answer(index);
  }

  /// Forgets the index of key (reloaded by the next search).
  void dropIndex(const Key& key) {
    std::unique_lock lock(index_mutex);
    indexes.erase(key);
  }

  std::string path;   // as given, for messages
  std::string file;   // absolute file name for reader connections
  bool shared_file;   // false for a private database that only the writer connection can see
  std::mutex write_mutex;
  Connection writer;
  std::mutex pool_mutex;
  std::vector<std::unique_ptr<Connection>> idle;
  std::shared_mutex index_mutex;
  std::map<Key, PlannerIndex> indexes;
};

SqliteExperienceStore::SqliteExperienceStore(const std::string& path) : impl_(std::make_unique<Impl>(path)) {}

SqliteExperienceStore::~SqliteExperienceStore() = default;

int SqliteExperienceStore::schemaVersion() { return kSchemaVersion; }

std::int64_t SqliteExperienceStore::add(const Experience& experience) {
  validateExperience(experience, "experience");
  std::lock_guard lock(impl_->write_mutex);
  Transaction transaction(impl_->writer, true);
  const auto [id, time] = impl_->insert(experience);
  transaction.commit();
  impl_->noteAdded(id, experience, time);
  return id;
}

std::vector<Experience> SqliteExperienceStore::search(const ExperienceQuery& query) const {
  validateQuery(query);
  if (query.limit == 0) return {};
  const Impl::Key key{query.planner, query.poison, static_cast<int>(query.features.size())};
  Impl::Lease lease(*impl_);
  Connection& connection = *lease;
  const auto limit = static_cast<std::int64_t>(
      std::min<std::size_t>(query.limit, static_cast<std::size_t>(std::numeric_limits<std::int64_t>::max())));

  if (query.features.size() == 0) {  // plain newest first, straight from the planner index
    Transaction snapshot(connection, false);
    std::vector<std::int64_t> ids;
    {
      Query q(connection, kNewestIds);
      q.bind(1, query.planner).bind(2, query.poison).bind(3, limit);
      while (q.step()) ids.push_back(q.integer(0));
    }
    std::vector<Experience> out;
    for (const std::int64_t id : ids)
      if (auto e = fetch(connection, id)) out.push_back(std::move(*e));
    snapshot.commit();
    return out;
  }

  std::vector<Experience> out;
  for (int attempt = 0; attempt < kSearchAttempts; ++attempt) {
    const std::vector<std::int64_t> ids = impl_->nearestIds(connection, key, query.features, query.limit);
    out.clear();
    bool stale = false;
    Transaction snapshot(connection, false);
    for (const std::int64_t id : ids) {
      if (auto e = fetch(connection, id)) out.push_back(std::move(*e));
      else stale = true;  // deleted by another connection since the index read it
    }
    snapshot.commit();
    if (!stale) break;
    impl_->dropIndex(key);
  }
  return out;
}

std::vector<Experience> SqliteExperienceStore::poisonExamples(const std::string& planner) const {
  if (planner.empty()) throw InvalidArgument("planner", "is empty");
  ExperienceQuery query;
  query.planner = planner;
  query.poison = true;
  query.limit = std::numeric_limits<std::size_t>::max();
  return search(query);
}

std::size_t SqliteExperienceStore::count(const std::string& planner) const {
  Impl::Lease lease(*impl_);
  Query q(*lease, planner.empty() ? kCountAll : kCountPlanner);
  if (!planner.empty()) q.bind(1, planner);
  return q.step() ? static_cast<std::size_t>(q.integer(0)) : 0;
}

void SqliteExperienceStore::exportJsonLines(std::ostream& out) const {
  Impl::Lease lease(*impl_);
  Connection& connection = *lease;
  Transaction snapshot(connection, false);
  {
    Query q(connection, kSelectAll);
    while (q.step()) {
      Experience e = readRow(q);
      e.assessments = readAssessments(connection, e.id);
      out << toJsonLine(e) << '\n';
    }
  }
  snapshot.commit();
  if (!out) throw Error("experience store '" + impl_->path + "': export: the output stream failed");
}

std::size_t SqliteExperienceStore::importJsonLines(std::istream& in) {
  std::vector<std::pair<std::size_t, Experience>> batch;  // (line number, entry)
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    try {
      Experience e = fromJsonLine(line);
      validateExperience(e, "experience");
      batch.emplace_back(number, std::move(e));
    } catch (const Error& error) {
      throw Error("experience import into '" + impl_->path + "': line " + std::to_string(number) + ": " + error.what());
    }
  }
  if (in.bad()) throw Error("experience import into '" + impl_->path + "': the input stream failed");

  std::lock_guard lock(impl_->write_mutex);
  Transaction transaction(impl_->writer, true);
  for (const auto& [number, e] : batch) {
    try {
      impl_->insert(e);
    } catch (const InvalidArgument& error) {
      throw Error("experience import into '" + impl_->path + "': line " + std::to_string(number) + ": " + error.what());
    }
  }
  transaction.commit();
  return batch.size();  // indexes pick the new rows up from the table on their next search
}

std::size_t SqliteExperienceStore::prune(std::optional<double> max_age_seconds, std::optional<std::size_t> max_count) {
  if (max_age_seconds && (!std::isfinite(*max_age_seconds) || *max_age_seconds < 0.0))
    throw InvalidArgument("max_age_seconds", "must be finite and >= 0");
  std::size_t removed = 0;
  std::lock_guard lock(impl_->write_mutex);
  Transaction transaction(impl_->writer, true);
  if (max_age_seconds) {
    Query q(impl_->writer, kPruneAge);
    q.bind(1, nowSeconds() - *max_age_seconds).run();
    removed += static_cast<std::size_t>(sqlite3_changes64(impl_->writer.handle()));
  }
  if (max_count) {
    const auto keep = static_cast<std::int64_t>(
        std::min<std::size_t>(*max_count, static_cast<std::size_t>(std::numeric_limits<std::int64_t>::max())));
    Query q(impl_->writer, kPruneCount);
    q.bind(1, keep).run();
    removed += static_cast<std::size_t>(sqlite3_changes64(impl_->writer.handle()));
  }
  transaction.commit();
  if (removed > 0) {
    std::unique_lock index_lock(impl_->index_mutex);
    impl_->indexes.clear();  // rebuilt from the table by the next search
  }
  return removed;
}

void SqliteExperienceStore::saveState(const std::string& key, const std::string& json) {
  if (key.empty()) throw InvalidArgument("key", "is empty");
  std::lock_guard lock(impl_->write_mutex);
  Query q(impl_->writer, kUpsertState);
  q.bind(1, key).bind(2, json).bind(3, nowSeconds()).run();
}

std::optional<std::string> SqliteExperienceStore::loadState(const std::string& key) const {
  if (key.empty()) throw InvalidArgument("key", "is empty");
  Impl::Lease lease(*impl_);
  Query q(*lease, kSelectState);
  q.bind(1, key);
  if (!q.step()) return std::nullopt;
  return q.text(0);
}

}  // namespace decant
