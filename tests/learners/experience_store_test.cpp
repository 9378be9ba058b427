// Tests of the SQLite experience store (issue 3 §4) on real database files in a temporary directory:
// exact round trips, nearest-first order against a brute-force sort, the incremental index, export
// and import, pruning, learner state, schema versions, threads, and a child killed by SIGKILL.

#include "decant/core/error.hpp"
#include "decant/core/random.hpp"
#include "decant/learners/experience_store.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

namespace decant {
namespace {

namespace fs = std::filesystem;

/// A fresh directory under the system's temp directory, removed with its contents afterwards.
class TempDir {
public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "decant_experience_XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw Error("mkdtemp failed for " + pattern);
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

private:
  fs::path path_;
};

bool bitwiseEqual(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         (a.size() == 0 || std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0);
}

/// Every field but the id equal, vectors and numbers bit for bit.
void expectSameEntry(const Experience& a, const Experience& b) {
  EXPECT_EQ(a.planner, b.planner);
  EXPECT_TRUE(bitwiseEqual(a.features, b.features)) << "features of " << a.id << " / " << b.id;
  EXPECT_EQ(a.situation_json, b.situation_json);
  EXPECT_TRUE(bitwiseEqual(a.parameters, b.parameters)) << "parameters of " << a.id << " / " << b.id;
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.score), std::bit_cast<std::uint64_t>(b.score));
  EXPECT_EQ(a.outcome, b.outcome);
  EXPECT_EQ(a.poison, b.poison);
  ASSERT_EQ(a.assessments.size(), b.assessments.size());
  for (std::size_t i = 0; i < a.assessments.size(); ++i) {
    EXPECT_EQ(a.assessments[i].stage, b.assessments[i].stage);
    EXPECT_EQ(a.assessments[i].reason, b.assessments[i].reason);
    EXPECT_EQ(a.assessments[i].bad, b.assessments[i].bad);
  }
  EXPECT_EQ(a.robot, b.robot);
  EXPECT_EQ(a.container, b.container);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.time), std::bit_cast<std::uint64_t>(b.time));
}

constexpr double kBaseTime = 1.7e9;  // [s since the epoch], a plausible recent time

/// A random entry of `planner` with `dimension` features; times fall on few distinct values so
/// that equal times (the second tie-breaker) occur.
Experience randomExperience(RandomStream& random, const std::string& planner, int dimension) {
  Experience e;
  e.planner = planner;
  e.features = Eigen::VectorXd(dimension);
  for (int i = 0; i < dimension; ++i) e.features[i] = random.uniform(-1.0, 1.0);
  e.parameters = Eigen::VectorXd(3);
  for (int i = 0; i < 3; ++i) e.parameters[i] = random.normal();
  e.score = random.uniform();
  e.situation_json = "{\"n\":" + std::to_string(random.uniformIndex(1000)) + "}";
  e.robot = "ur5";
  e.container = "cup_wide";
  e.time = kBaseTime + static_cast<double>(random.uniformIndex(50));
  if (random.uniform() < 0.3) e.assessments.push_back({"grasp", "slipped", true});
  return e;
}

/// The plain coordinate-order squared distance the store uses, so exact ties stay exact here too.
double distance2(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double sum = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const double d = a[i] - b[i];
    sum += d * d;
  }
  return sum;
}

/// Ids of the k best of `all` for query: nearest, then newest time, then largest id.
std::vector<std::int64_t> bruteForce(const std::vector<Experience>& all, const Eigen::VectorXd& query, std::size_t k) {
  std::vector<std::tuple<double, double, std::int64_t>> ranked;
  for (const auto& e : all) ranked.emplace_back(distance2(e.features, query), -e.time, -e.id);
  std::sort(ranked.begin(), ranked.end());
  std::vector<std::int64_t> ids;
  for (std::size_t i = 0; i < std::min(k, ranked.size()); ++i) ids.push_back(-std::get<2>(ranked[i]));
  return ids;
}

std::vector<std::int64_t> idsOf(const std::vector<Experience>& entries) {
  std::vector<std::int64_t> ids;
  for (const auto& e : entries) ids.push_back(e.id);
  return ids;
}

std::vector<std::int64_t> nearestIds(const ExperienceStore& store, const std::string& planner,
                                     const Eigen::VectorXd& query, std::size_t k, bool poison = false) {
  ExperienceQuery q;
  q.planner = planner;
  q.features = query;
  q.limit = k;
  q.poison = poison;
  return idsOf(store.search(q));
}

/// Every entry of the store, via export (the public way to list everything).
std::vector<Experience> allEntries(const ExperienceStore& store) {
  std::stringstream text;
  store.exportJsonLines(text);
  SqliteExperienceStore scratch(":memory:");
  scratch.importJsonLines(text);
  std::vector<Experience> out;
  for (const std::string planner : {"grasp", "pour", "path", "crash"}) {
    for (const bool poison : {false, true}) {
      ExperienceQuery q;
      q.planner = planner;
      q.poison = poison;
      q.limit = std::numeric_limits<std::size_t>::max();
      for (auto& e : scratch.search(q)) out.push_back(std::move(e));
    }
  }
  return out;
}

/// Runs one SQL statement with sqlite3 directly and returns the first column of the first row.
std::string sqliteScalar(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    throw Error("cannot open " + path);
  }
  sqlite3_stmt* stmt = nullptr;
  std::string result;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK && sqlite3_step(stmt) == SQLITE_ROW) {
    const auto* text = sqlite3_column_text(stmt, 0);
    result = text ? reinterpret_cast<const char*>(text) : "";
  } else {
    result = std::string("error: ") + sqlite3_errmsg(db);
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return result;
}

TEST(SqliteExperienceStore, AddAndSearchRoundTripExactly) {
  TempDir dir;
  SqliteExperienceStore store(dir.file("store.db"));
  Experience e;
  e.planner = "grasp";
  e.features = Eigen::VectorXd(5);
  e.features << 1.0 / 3.0, -0.0, 5e-324, 1e300, -2.5;
  e.parameters = Eigen::VectorXd(3);
  e.parameters << std::nextafter(1.0, 2.0), -1e-310, 0.1;
  e.situation_json = "{\"source\":\"cup\",\"note\":\"quote \\\" and newline\\n\"}";
  e.score = 0.7071067811865476;
  e.outcome = "failure";
  e.assessments = {{"pregrasp", "ik failed", true}, {"flow_control", "", false}};
  e.robot = "ur5";
  e.container = "bottle_small";
  e.time = 1712345678.123456;
  e.id = store.add(e);
  EXPECT_GT(e.id, 0);

  ExperienceQuery q;
  q.planner = "grasp";
  q.features = e.features;
  const auto found = store.search(q);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].id, e.id);
  expectSameEntry(found[0], e);
  EXPECT_EQ(store.count(), 1u);
  EXPECT_EQ(store.count("grasp"), 1u);
  EXPECT_EQ(store.count("pour"), 0u);

  // Time 0 means "now".
  Experience later = e;
  later.time = 0.0;
  const double before = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  store.add(later);
  q.features = Eigen::VectorXd();
  const auto newest = store.search(q);
  ASSERT_EQ(newest.size(), 2u);
  EXPECT_GE(newest[0].time, before - 1.0);
  EXPECT_LE(newest[0].time, before + 60.0);
}

TEST(SqliteExperienceStore, NearestFirstMatchesBruteForceWithExactTies) {
  TempDir dir;
  SqliteExperienceStore store(dir.file("store.db"));
  RandomStream random(11);
  constexpr int kDimension = 6;
  constexpr int kEntries = 2000;
  std::vector<Experience> all;
  for (int i = 0; i < kEntries; ++i) {
    Experience e = randomExperience(random, "grasp", kDimension);
    // Every fifth entry repeats an earlier situation exactly: equal distances to any query, so
    // the order falls to time, and (times repeat too) to id.
    if (i >= 10 && i % 5 == 0) e.features = all[random.uniformIndex(all.size())].features;
    e.id = store.add(e);
    all.push_back(e);
  }
  // 40 copies of one situation with one time: only the id can order them.
  Eigen::VectorXd crowded = all[3].features;
  for (int i = 0; i < 40; ++i) {
    Experience e = randomExperience(random, "grasp", kDimension);
    e.features = crowded;
    e.time = kBaseTime + 7.0;
    e.id = store.add(e);
    all.push_back(e);
  }

  std::vector<Eigen::VectorXd> queries;
  for (int i = 0; i < 20; ++i) {
    Eigen::VectorXd q(kDimension);
    for (int j = 0; j < kDimension; ++j) q[j] = random.uniform(-1.2, 1.2);
    queries.push_back(q);
  }
  for (int i = 0; i < 10; ++i) queries.push_back(all[random.uniformIndex(all.size())].features);
  queries.push_back(crowded);
  for (const std::size_t k : {std::size_t{1}, std::size_t{5}, std::size_t{50}, std::size_t{3000}}) {
    for (const auto& q : queries) {
      ASSERT_EQ(nearestIds(store, "grasp", q, k), bruteForce(all, q, k)) << "k = " << k;
    }
  }
  // The crowded situation: its 41 entries come first, newest first.
  const auto top = store.search({"grasp", crowded, 41, false});
  ASSERT_EQ(top.size(), 41u);
  for (std::size_t i = 1; i < top.size(); ++i) {
    EXPECT_EQ(distance2(top[i].features, crowded), 0.0);
    const bool newer = top[i - 1].time > top[i].time || (top[i - 1].time == top[i].time && top[i - 1].id > top[i].id);
    EXPECT_TRUE(newer) << "position " << i;
  }
  // An empty feature vector: plain newest first.
  const auto newest = store.search({"grasp", Eigen::VectorXd(), 30, false});
  std::vector<Experience> by_time = all;
  std::sort(by_time.begin(), by_time.end(), [](const Experience& a, const Experience& b) {
    return a.time != b.time ? a.time > b.time : a.id > b.id;
  });
  by_time.resize(30);
  EXPECT_EQ(idsOf(newest), idsOf(by_time));
}

TEST(SqliteExperienceStore, IndexAgreesWithBruteForceAfterInterleavedAddsAndReopening) {
  TempDir dir;
  const std::string path = dir.file("store.db");
  RandomStream random(5);
  constexpr int kDimension = 12;
  std::vector<Experience> all;
  const auto check = [&](const ExperienceStore& store, const char* when) {
    for (int i = 0; i < 8; ++i) {
      Eigen::VectorXd q(kDimension);
      for (int j = 0; j < kDimension; ++j) q[j] = random.uniform(-1.0, 1.0);
      ASSERT_EQ(nearestIds(store, "pour", q, 7), bruteForce(all, q, 7)) << when << ", " << all.size() << " entries";
    }
  };
  {
    SqliteExperienceStore store(path);
    SqliteExperienceStore other(path);  // a second connection, as another process would have
    check(store, "empty");
    // Batches that grow past the tail limits, so the tree is rebuilt several times.
    for (const int batch : {1, 10, 100, 600, 50, 900, 3}) {
      for (int i = 0; i < batch; ++i) {
        Experience e = randomExperience(random, "pour", kDimension);
        e.id = store.add(e);
        all.push_back(e);
      }
      check(store, "after a batch");
      check(other, "through another connection");
    }
  }
  SqliteExperienceStore reopened(path);
  check(reopened, "after reopening");
  EXPECT_EQ(reopened.count("pour"), all.size());
}

TEST(SqliteExperienceStore, PlannersAndPoisonEntriesAreSeparate) {
  TempDir dir;
  SqliteExperienceStore store(dir.file("store.db"));
  RandomStream random(2);
  std::set<std::int64_t> grasp, grasp_poison, pour;
  for (int i = 0; i < 60; ++i) {
    Experience e = randomExperience(random, i % 3 == 2 ? "pour" : "grasp", i % 3 == 2 ? 4 : 12);
    e.poison = i % 3 == 1;
    const std::int64_t id = store.add(e);
    (e.planner == "pour" ? pour : e.poison ? grasp_poison : grasp).insert(id);
  }
  const Eigen::VectorXd q12 = Eigen::VectorXd::Zero(12), q4 = Eigen::VectorXd::Zero(4);
  const auto as_set = [](const std::vector<std::int64_t>& ids) {
    return std::set<std::int64_t>(ids.begin(), ids.end());
  };
  EXPECT_EQ(as_set(nearestIds(store, "grasp", q12, 100)), grasp);
  EXPECT_EQ(as_set(nearestIds(store, "grasp", q12, 100, true)), grasp_poison);
  EXPECT_EQ(as_set(nearestIds(store, "pour", q4, 100)), pour);
  EXPECT_TRUE(nearestIds(store, "pour", q4, 100, true).empty());
  EXPECT_TRUE(nearestIds(store, "path", q4, 100).empty());
  EXPECT_EQ(as_set(idsOf(store.poisonExamples("grasp"))), grasp_poison);
  for (const auto& e : store.poisonExamples("grasp")) EXPECT_TRUE(e.poison);
  EXPECT_EQ(store.count("grasp"), grasp.size() + grasp_poison.size());
  EXPECT_EQ(store.count(), 60u);
}

// One store serving two arms: the path planner's features are the target and the start joints,
// so a six-joint arm files 12 and a seven-joint arm 13 under the same planner. Both are kept and
// every search, poison included, answers from the query's own group, also after reopening.
TEST(SqliteExperienceStore, EntriesWithAnotherFeatureCountAreKeptApart) {
  TempDir dir;
  const std::string file = dir.file("store.db");
  RandomStream random(5);
  std::set<std::int64_t> six, seven, seven_poison;
  {
    SqliteExperienceStore store(file);
    for (int i = 0; i < 40; ++i) {
      const bool seven_joints = random.uniform() < 0.5;
      Experience e = randomExperience(random, "path", seven_joints ? 13 : 12);
      e.poison = seven_joints && random.uniform() < 0.3;
      const std::int64_t id = store.add(e);
      (seven_joints ? (e.poison ? seven_poison : seven) : six).insert(id);
    }
  }
  ASSERT_FALSE(six.empty());
  ASSERT_FALSE(seven.empty());
  ASSERT_FALSE(seven_poison.empty());
  SqliteExperienceStore store(file);
  const auto ids = [&](int dimension, bool poison) {
    std::set<std::int64_t> out;
    for (const Experience& e : store.search({"path", Eigen::VectorXd::Zero(dimension), 100, poison})) {
      EXPECT_EQ(e.features.size(), dimension);
      out.insert(e.id);
    }
    return out;
  };
  EXPECT_EQ(ids(12, false), six);
  EXPECT_EQ(ids(13, false), seven);
  EXPECT_EQ(ids(13, true), seven_poison);
  EXPECT_TRUE(ids(12, true).empty());
  EXPECT_TRUE(ids(3, false).empty());  // no entry of that count: nothing near, not an error
  // An add after the indexes are built joins only its own group.
  const std::int64_t late = store.add(randomExperience(random, "path", 12));
  six.insert(late);
  EXPECT_EQ(ids(12, false), six);
  EXPECT_EQ(ids(13, false), seven);
  EXPECT_EQ(store.count("path"), six.size() + seven.size() + seven_poison.size());
}

TEST(SqliteExperienceStore, RefusesBadArgumentsNamingTheField) {
  TempDir dir;
  SqliteExperienceStore store(dir.file("store.db"));
  RandomStream random(3);
  store.add(randomExperience(random, "grasp", 12));

  const auto argumentOf = [&](const Experience& e) {
    try {
      store.add(e);
    } catch (const InvalidArgument& error) {
      return error.argument();
    }
    return std::string("(accepted)");
  };
  Experience e;
  e = randomExperience(random, "", 12);
  EXPECT_EQ(argumentOf(e), "experience.planner");
  e = randomExperience(random, "grasp", 12);
  e.parameters[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(argumentOf(e), "experience.parameters[2]");
  e = randomExperience(random, "grasp", 12);
  e.features[4] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(argumentOf(e), "experience.features[4]");
  e = randomExperience(random, "grasp", 12);
  e.score = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(argumentOf(e), "experience.score");
  e = randomExperience(random, "grasp", 12);
  e.time = -1.0;
  EXPECT_EQ(argumentOf(e), "experience.time");
  EXPECT_EQ(store.count(), 1u);

  EXPECT_THROW(store.search({"", Eigen::VectorXd::Zero(12), 5, false}), InvalidArgument);
  Eigen::VectorXd nan_query = Eigen::VectorXd::Zero(12);
  nan_query[1] = std::numeric_limits<double>::quiet_NaN();
  try {
    store.search({"grasp", nan_query, 5, false});
    ADD_FAILURE() << "a NaN query was accepted";
  } catch (const InvalidArgument& error) {
    EXPECT_EQ(error.argument(), "query.features[1]");
  }
  EXPECT_THROW(store.prune(-1.0, std::nullopt), InvalidArgument);
  EXPECT_THROW(store.saveState("", "{}"), InvalidArgument);
}

TEST(SqliteExperienceStore, ExportThenImportGivesIdenticalEntries) {
  TempDir dir;
  SqliteExperienceStore source(dir.file("source.db"));
  RandomStream random(8);
  std::vector<Experience> added;
  for (int i = 0; i < 200; ++i) {
    Experience e = randomExperience(random, i % 2 ? "grasp" : "path", i % 2 ? 12 : 7);
    e.poison = i % 7 == 0;
    if (i == 4) {
      e.features[0] = -0.0;
      e.features[1] = 5e-324;
      e.parameters[0] = 1.0 / 3.0;
      e.situation_json = "{\"name\":\"tab\\there, \\\"quoted\\\", caf\xc3\xa9, \\u0001\"}\n";
      e.robot = "robot \"x\"\\";
      e.assessments = {{"post_pour", "spilled\nagain", true}, {"", "", false}};
    }
    e.id = source.add(e);
    added.push_back(e);
  }
  std::stringstream text;
  source.exportJsonLines(text);
  const std::string exported = text.str();
  EXPECT_EQ(static_cast<std::size_t>(std::count(exported.begin(), exported.end(), '\n')), added.size());

  SqliteExperienceStore copy(dir.file("copy.db"));
  std::stringstream in(exported);
  EXPECT_EQ(copy.importJsonLines(in), added.size());
  EXPECT_EQ(copy.count(), added.size());
  std::stringstream again;
  copy.exportJsonLines(again);
  std::vector<Experience> imported = allEntries(copy);
  std::vector<Experience> original = allEntries(source);
  ASSERT_EQ(imported.size(), original.size());
  for (std::size_t i = 0; i < original.size(); ++i) expectSameEntry(imported[i], original[i]);
  // The fresh store assigns the same ids in the same order, so even the text is identical.
  EXPECT_EQ(again.str(), exported);
  // And searches agree.
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(12, 0.1);
  EXPECT_EQ(nearestIds(copy, "grasp", q, 10), nearestIds(source, "grasp", q, 10));
}

TEST(SqliteExperienceStore, ExportLinesKeepTheirLayoutAndRandomBitPatternsRoundTrip) {
  SqliteExperienceStore store(":memory:");
  Experience e;
  e.planner = "grasp";
  e.features = Eigen::Vector3d(0.1, -0.0, 1.0 / 3.0);
  e.parameters = Eigen::Vector2d(2.0, 5e-324);
  e.situation_json = "{\"a\": 1}";
  e.score = 0.5;
  e.assessments = {{"grasp", "slipped \"twice\"", true}};
  e.robot = "ur5";
  e.container = "cup_wide";
  e.time = 1700000000.25;
  store.add(e);
  std::stringstream line;
  store.exportJsonLines(line);
  EXPECT_EQ(line.str(),
            R"({"id":1,"planner":"grasp","poison":false,"features":[0.1,-0,0.3333333333333333],"situation_json":"{\"a\": 1}",)"
            R"("parameters":[2,5e-324],"score":0.5,"outcome":"success","assessments":[{"stage":"grasp","reason":"slipped \"twice\"",)"
            R"("bad":true}],"robot":"ur5","container":"cup_wide","time":1700000000.25})"
            "\n");

  // Features, parameters and scores of random bit patterns (every exponent, subnormals) come back bit for bit.
  std::mt19937_64 bits(41);
  const auto finite = [&bits] {
    while (true) {
      const double v = std::bit_cast<double>(bits());
      if (std::isfinite(v)) return v;
    }
  };
  SqliteExperienceStore source(":memory:");
  for (int i = 0; i < 100; ++i) {
    Experience r;
    r.planner = "pour";
    r.features = Eigen::VectorXd(6);
    for (Eigen::Index k = 0; k < 6; ++k) r.features[k] = finite();
    r.parameters = Eigen::VectorXd(4);
    for (Eigen::Index k = 0; k < 4; ++k) r.parameters[k] = finite();
    r.score = finite();
    r.time = kBaseTime + i;
    source.add(r);
  }
  std::stringstream text;
  source.exportJsonLines(text);
  SqliteExperienceStore copy(":memory:");
  std::stringstream in(text.str());
  ASSERT_EQ(copy.importJsonLines(in), 100u);
  const std::vector<Experience> original = allEntries(source), imported = allEntries(copy);
  ASSERT_EQ(imported.size(), 100u);
  for (std::size_t i = 0; i < original.size(); ++i) expectSameEntry(imported[i], original[i]);
  std::stringstream again;
  copy.exportJsonLines(again);
  EXPECT_EQ(again.str(), text.str());
}

TEST(SqliteExperienceStore, ImportWithABadLineThrowsNamingItAndImportsNothing) {
  TempDir dir;
  SqliteExperienceStore source(dir.file("source.db"));
  RandomStream random(4);
  for (int i = 0; i < 4; ++i) source.add(randomExperience(random, "grasp", 12));
  std::stringstream text;
  source.exportJsonLines(text);
  std::vector<std::string> lines;
  for (std::string line; std::getline(text, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 4u);

  const std::string nan_parameter = [&] {
    std::string line = lines[2];
    const auto at = line.find("\"parameters\":[") + std::string("\"parameters\":[").size();
    return line.substr(0, at) + "1e999," + line.substr(at);
  }();
  const std::string text_feature = [&] {
    std::string line = lines[2];
    const auto at = line.find("\"features\":[") + std::string("\"features\":[").size();
    return line.substr(0, at) + "\"0.5\"," + line.substr(at);
  }();
  for (const std::string& bad : {std::string("{\"planner\": \"grasp\", \"features\": [1, 2"),
                                 std::string("{\"planner\":\"grasp\",\"parameters\":[],\"score\":1}"),
                                 std::string("[1, 2, 3]"), nan_parameter, text_feature}) {
    SqliteExperienceStore target(dir.file("target.db"));
    std::stringstream in(lines[0] + "\n" + lines[1] + "\n" + bad + "\n" + lines[3] + "\n");
    try {
      target.importJsonLines(in);
      ADD_FAILURE() << "imported a bad line: " << bad;
    } catch (const Error& error) {
      EXPECT_NE(std::string(error.what()).find("line 3"), std::string::npos) << error.what();
    }
    EXPECT_EQ(target.count(), 0u) << bad;
  }
}

TEST(SqliteExperienceStore, PrunesByAgeAndByCountKeepingTheIndexInSync) {
  TempDir dir;
  const std::string path = dir.file("store.db");
  SqliteExperienceStore store(path);
  RandomStream random(6);
  const double now = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  constexpr double kHour = 3600.0;
  std::vector<Experience> all;
  for (int i = 0; i < 100; ++i) {
    Experience e = randomExperience(random, "grasp", 12);
    e.time = now - kHour * i;  // entry i is i hours old
    e.assessments = {{"grasp", "test", true}};
    e.id = store.add(e);
    all.push_back(e);
  }
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(12);
  EXPECT_EQ(nearestIds(store, "grasp", q, 200).size(), 100u);  // index loaded

  EXPECT_EQ(store.prune(kHour * 49.5, std::nullopt), 50u);  // hours 50..99 go
  all.resize(50);
  EXPECT_EQ(store.count(), 50u);
  EXPECT_EQ(nearestIds(store, "grasp", q, 200), bruteForce(all, q, 200));

  EXPECT_EQ(store.prune(std::nullopt, 20), 30u);  // the 20 newest stay
  all.resize(20);
  EXPECT_EQ(nearestIds(store, "grasp", q, 200), bruteForce(all, q, 200));
  EXPECT_EQ(store.prune(kHour * 1e6, 1000), 0u);
  EXPECT_EQ(sqliteScalar(path, "SELECT count(*) FROM assessments"), "20");

  // Both at once: age first (hours 10..19 go), then the count.
  EXPECT_EQ(store.prune(kHour * 9.5, 4), 16u);
  all.resize(4);
  EXPECT_EQ(nearestIds(store, "grasp", q, 200), bruteForce(all, q, 200));
  // New entries after a prune still get new ids and are found.
  Experience e = randomExperience(random, "grasp", 12);
  e.time = now;
  e.id = store.add(e);
  EXPECT_GT(e.id, all.front().id);
  all.push_back(e);
  EXPECT_EQ(nearestIds(store, "grasp", q, 200), bruteForce(all, q, 200));

  // A prune through another connection (as by another process): this store's index still holds
  // the deleted ids, notices when it cannot fetch them, and reloads.
  for (int i = 0; i < 30; ++i) {
    Experience more = randomExperience(random, "grasp", 12);
    more.time = now + i + 1.0;
    more.id = store.add(more);
    all.insert(all.begin(), more);
  }
  EXPECT_EQ(nearestIds(store, "grasp", q, 200), bruteForce(all, q, 200));
  {
    SqliteExperienceStore other(path);
    EXPECT_EQ(other.prune(std::nullopt, 12), 23u);
  }
  all.resize(12);
  EXPECT_EQ(nearestIds(store, "grasp", q, 5), bruteForce(all, q, 5));
  EXPECT_EQ(nearestIds(store, "grasp", q, 200), bruteForce(all, q, 200));
}

TEST(SqliteExperienceStore, LearnerStateUpserts) {
  TempDir dir;
  const std::string path = dir.file("store.db");
  {
    SqliteExperienceStore store(path);
    EXPECT_FALSE(store.loadState("skill_selection/cup_wide/rice").has_value());
    store.saveState("skill_selection/cup_wide/rice", "{\"mu\":[1,0.5,0.5]}");
    store.saveState("skill_selection/cup_wide/rice", "{\"mu\":[0.9,0.6,0.5]}");
    store.saveState("shaking_b/axis", "{\"mean\":0.785}");
    EXPECT_EQ(store.loadState("skill_selection/cup_wide/rice").value(), "{\"mu\":[0.9,0.6,0.5]}");
  }
  SqliteExperienceStore reopened(path);
  EXPECT_EQ(reopened.loadState("skill_selection/cup_wide/rice").value(), "{\"mu\":[0.9,0.6,0.5]}");
  EXPECT_EQ(reopened.loadState("shaking_b/axis").value(), "{\"mean\":0.785}");
  EXPECT_EQ(sqliteScalar(path, "SELECT count(*) FROM learner_state"), "2");
}

TEST(SqliteExperienceStore, SchemaVersionIsWrittenAndNewerFilesAreRefused) {
  TempDir dir;
  const std::string path = dir.file("store.db");
  { SqliteExperienceStore store(path); }
  EXPECT_EQ(sqliteScalar(path, "PRAGMA user_version"), std::to_string(SqliteExperienceStore::schemaVersion()));
  EXPECT_EQ(sqliteScalar(path, "PRAGMA journal_mode"), "wal");
  { SqliteExperienceStore again(path); }  // reopening a current file is fine
  sqliteScalar(path, "PRAGMA user_version = 999");
  try {
    SqliteExperienceStore newer(path);
    ADD_FAILURE() << "opened a file of schema version 999";
  } catch (const Error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("999"), std::string::npos) << message;
  }
  EXPECT_EQ(sqliteScalar(path, "PRAGMA user_version"), "999");  // untouched

  const std::string junk = dir.file("junk.db");
  std::ofstream(junk) << "this is not an SQLite database, just some text that is long enough to have a header\n";
  try {
    SqliteExperienceStore bad(junk);
    ADD_FAILURE() << "opened a text file";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find(junk), std::string::npos) << error.what();
  }
  EXPECT_THROW(SqliteExperienceStore(dir.file("no/such/dir/store.db")), Error);
}

TEST(SqliteExperienceStore, InMemoryStoreWorks) {
  SqliteExperienceStore store(":memory:");
  RandomStream random(9);
  std::vector<Experience> all;
  for (int i = 0; i < 300; ++i) {
    Experience e = randomExperience(random, "grasp", 3);
    e.id = store.add(e);
    all.push_back(e);
  }
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(3, 0.25);
  EXPECT_EQ(nearestIds(store, "grasp", q, 9), bruteForce(all, q, 9));
}

TEST(SqliteExperienceStore, OneWriterAndTwoReadersRunTogether) {
  TempDir dir;
  const std::string path = dir.file("store.db");
  SqliteExperienceStore store(path);
  SqliteExperienceStore other(path);  // the second reader's own connection
  RandomStream seed_random(21);
  constexpr int kDimension = 12;
  constexpr int kInitial = 200;
  constexpr int kWrites = 1500;
  std::vector<Experience> all;
  for (int i = 0; i < kInitial; ++i) {
    Experience e = randomExperience(seed_random, "grasp", kDimension);
    e.id = store.add(e);
    all.push_back(e);
  }

  std::atomic<bool> done{false};
  std::mutex errors_mutex;
  std::vector<std::string> errors;
  const auto record = [&](const std::string& what) {
    std::lock_guard lock(errors_mutex);
    errors.push_back(what);
  };
  std::vector<Experience> written;
  std::thread writer([&] {
    try {
      RandomStream random(22);
      for (int i = 0; i < kWrites; ++i) {
        Experience e = randomExperience(random, "grasp", kDimension);
        e.id = store.add(e);
        written.push_back(e);
        if (i % 100 == 0) store.saveState("writer/progress", std::to_string(i));
      }
    } catch (const std::exception& error) {
      record(std::string("writer: ") + error.what());
    }
    done = true;
  });
  std::atomic<long> reads{0};
  const auto reader = [&](const ExperienceStore& source, std::uint64_t seed) {
    try {
      RandomStream random(seed);
      std::size_t last_count = 0;
      while (!done || reads < 20) {
        Eigen::VectorXd q(kDimension);
        for (int j = 0; j < kDimension; ++j) q[j] = random.uniform(-1.0, 1.0);
        const auto found = source.search({"grasp", q, 10, false});
        if (found.size() != 10) record("a search returned " + std::to_string(found.size()) + " entries");
        for (std::size_t i = 1; i < found.size(); ++i) {
          const double a = distance2(found[i - 1].features, q), b = distance2(found[i].features, q);
          if (a > b) record("results out of order");
        }
        const std::size_t count = source.count("grasp");
        if (count < last_count) record("the count went down");
        last_count = count;
        const auto newest = source.search({"grasp", Eigen::VectorXd(), 3, false});
        if (newest.size() != 3) record("a newest-first search returned " + std::to_string(newest.size()));
        source.loadState("writer/progress");
        ++reads;
      }
    } catch (const std::exception& error) {
      record(std::string("reader: ") + error.what());
    }
  };
  std::thread reader_a(reader, std::cref(store), 23);
  std::thread reader_b(reader, std::cref(other), 24);
  writer.join();
  reader_a.join();
  reader_b.join();
  for (const auto& error : errors) ADD_FAILURE() << error;
  EXPECT_GE(reads.load(), 20);
  all.insert(all.end(), written.begin(), written.end());
  EXPECT_EQ(other.count("grasp"), all.size());
  for (int i = 0; i < 5; ++i) {
    Eigen::VectorXd q(kDimension);
    for (int j = 0; j < kDimension; ++j) q[j] = seed_random.uniform(-1.0, 1.0);
    EXPECT_EQ(nearestIds(other, "grasp", q, 10), bruteForce(all, q, 10));
    EXPECT_EQ(nearestIds(store, "grasp", q, 10), bruteForce(all, q, 10));
  }
}

/// The child of the crash test: adds entries forever, reporting each id once add() returned.
[[noreturn]] void crashChild(const std::string& path, int report_fd, std::uint64_t seed) {
  try {
    SqliteExperienceStore store(path);
    RandomStream random(seed);
    for (;;) {
      Experience e = randomExperience(random, "crash", 12);
      e.situation_json = std::string(static_cast<std::size_t>(random.uniformIndex(4000)), 'x');  // vary page use
      const std::int64_t id = store.add(e);
      if (write(report_fd, &id, sizeof id) != static_cast<ssize_t>(sizeof id)) _exit(3);
    }
  } catch (...) {
    _exit(2);
  }
}

TEST(SqliteExperienceStore, CommittedInsertsSurviveSigkill) {
  TempDir dir;
  const std::string path = dir.file("store.db");
  constexpr int kRounds = 3;                 // kill, reopen and continue this many times
  constexpr std::size_t kIdsPerRound = 400;  // reported commits to wait for before the kill
  std::vector<std::int64_t> reported;
  for (int round = 0; round < kRounds; ++round) {
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      close(fds[0]);
      crashChild(path, fds[1], 100 + static_cast<std::uint64_t>(round));
    }
    close(fds[1]);
    std::int64_t id = 0;
    std::size_t got = 0;
    while (got < kIdsPerRound && read(fds[0], &id, sizeof id) == static_cast<ssize_t>(sizeof id)) {
      reported.push_back(id);
      ++got;
    }
    ASSERT_EQ(kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
        << "the child ended by itself (exit code " << (WIFEXITED(status) ? WEXITSTATUS(status) : -1) << ")";
    // Ids written to the pipe before the kill were committed too.
    while (read(fds[0], &id, sizeof id) == static_cast<ssize_t>(sizeof id)) reported.push_back(id);
    close(fds[0]);
    ASSERT_GE(got, kIdsPerRound) << "the child stopped reporting in round " << round;
  }

  SqliteExperienceStore reopened(path);
  ExperienceQuery all;
  all.planner = "crash";
  all.limit = std::numeric_limits<std::size_t>::max();
  std::set<std::int64_t> present;
  for (const auto& e : reopened.search(all)) {
    present.insert(e.id);
    EXPECT_EQ(e.features.size(), 12);
  }
  std::size_t missing = 0;
  for (const std::int64_t id : reported) missing += present.count(id) == 0;
  EXPECT_EQ(missing, 0u) << "of " << reported.size() << " reported commits";
  EXPECT_EQ(std::set<std::int64_t>(reported.begin(), reported.end()).size(), reported.size()) << "ids reused";
  EXPECT_EQ(sqliteScalar(path, "PRAGMA integrity_check"), "ok");
  // The index of the reopened store covers what the killed writers left.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(12);
  EXPECT_EQ(nearestIds(reopened, "crash", q, present.size()).size(), present.size());
}

}  // namespace
}  // namespace decant
