// `decant store export|import|stats|prune --store FILE [...]`: the experience store's tools (issue
// 7 §2): JSON lines out and in (ExperienceStore::exportJsonLines / importJsonLines), counts per
// planner, and pruning by age or count.

#include "commands.hpp"
#include "option_checks.hpp"

#include "decant/core/error.hpp"
#include "decant/core/json.hpp"
#include "decant/learners/experience_store.hpp"

#include <CLI/CLI.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>

namespace decant::cli {
namespace {

/// The planners whose entries the service stores (ReportOutcomeRequest.planner; a grasp's by family).
constexpr const char* kPlanners[] = {"grasp", "grasp_handle", "grasp_rim", "pour", "path", "regrasp"};

/// Opens an existing store file; export, stats and prune do not create one.
std::unique_ptr<SqliteExperienceStore> openExisting(const std::string& path) {
  if (path.empty()) throw InvalidArgument("--store", "is required (the experience store's SQLite file)");
  std::error_code ignored;
  if (!std::filesystem::is_regular_file(path, ignored)) throw Error("experience store '" + path + "': no such file");
  return std::make_unique<SqliteExperienceStore>(path);
}

int exportStore(const std::string& store_path, const std::string& out_path) {
  const auto store = openExisting(store_path);
  if (out_path.empty()) {
    store->exportJsonLines(std::cout);
    std::cout.flush();
    return 0;
  }
  std::ofstream out(out_path);
  if (!out) throw Error("--out '" + out_path + "': cannot be written");
  store->exportJsonLines(out);
  out.close();
  if (!out) throw Error("--out '" + out_path + "': writing failed");
  std::cout << "exported " << store->count() << " entries of " << store_path << " to " << out_path << '\n';
  return 0;
}

int importStore(const std::string& store_path, const std::string& in_path) {
  if (store_path.empty()) throw InvalidArgument("--store", "is required (the experience store's SQLite file)");
  if (in_path.empty()) throw InvalidArgument("--in", "is required (a JSON-lines file from `decant store export`)");
  std::ifstream in(in_path);
  if (!in) throw Error("--in '" + in_path + "': cannot be read");
  SqliteExperienceStore store(store_path);
  const std::size_t imported = store.importJsonLines(in);  // Error naming the line; nothing kept then
  std::cout << "imported " << imported << " entries from " << in_path << " into " << store_path << " (now "
            << store.count() << ")\n";
  return 0;
}

int storeStats(const std::string& store_path, bool json) {
  const auto store = openExisting(store_path);
  const std::size_t total = store->count();
  std::size_t known = 0;
  JsonWriter w;
  if (json) {
    w.beginObject().key("store").string(store_path).key("schema_version").integer(SqliteExperienceStore::schemaVersion());
    w.key("entries").unsignedInteger(total).key("by_planner").beginObject();
  } else {
    std::cout << "experience store " << store_path << " (schema " << SqliteExperienceStore::schemaVersion()
              << "): " << total << " entries\n";
  }
  for (const char* planner : kPlanners) {
    const std::size_t entries = store->count(planner);
    const std::size_t poison = store->poisonExamples(planner).size();
    known += entries;
    if (json) {
      w.key(planner).beginObject().key("entries").unsignedInteger(entries).key("poison").unsignedInteger(poison).endObject();
    } else {
      std::cout << "  " << planner << ": " << entries << " entries (" << entries - poison << " successes, " << poison
                << " bad examples)\n";
    }
  }
  if (json) {
    std::cout << w.endObject().key("other").unsignedInteger(total - known).endObject().take() << '\n';
  } else if (total > known) {
    std::cout << "  other planners: " << total - known << " entries\n";
  }
  return 0;
}

int pruneStore(const std::string& store_path, std::optional<double> older_than, std::optional<std::size_t> keep) {
  if (!older_than && !keep) throw InvalidArgument("prune", "expects --older-than SECONDS, --keep N or both");
  const auto store = openExisting(store_path);
  const std::size_t removed = store->prune(older_than, keep);
  std::cout << "pruned " << removed << " entries of " << store_path << " (" << store->count() << " left)\n";
  return 0;
}

}  // namespace

CLI::App* addStoreCommand(CLI::App& app, StoreSettings& settings) {
  CLI::App* store = app.add_subcommand(
      "store", "the experience store: JSON lines out and in, counts, pruning by age or count");
  store->require_subcommand(0, 1);  // none: main names the actions
  const auto action = [&](const char* name, const char* description) {
    CLI::App* command = store->add_subcommand(name, description);
    command->add_option("--store", settings.store, "the experience store's SQLite file")->type_name("FILE")->required();
    command->parse_complete_callback([&settings, name = std::string(name)] { settings.action = name; });
    return command;
  };
  action("export", "every entry as JSON lines")
      ->add_option("--out", settings.out, "the JSON-lines file to write (default: standard output)")->type_name("FILE.jsonl");
  action("import", "add the entries of an export (all or none)")
      ->add_option("--in", settings.in, "a JSON-lines file from `decant store export`")->type_name("FILE.jsonl")->required();
  action("stats", "entries and bad examples per planner")
      ->add_flag("--json", settings.json, "print the counts as one JSON object");
  CLI::App* prune = action("prune", "remove entries older than SECONDS, then all but the newest N (at least one of the two)");
  prune->add_option("--older-than", settings.older_than, "remove the entries older than this [s]")
      ->type_name("SECONDS")->transform(nonNegativeNumber());
  prune->add_option("--keep", settings.keep, "then keep the newest N entries")->type_name("N")->transform(nonNegativeInteger());
  return store;
}

int runStore(const StoreSettings& settings) {
  const std::string& action = settings.action;
  if (action == "export") return exportStore(settings.store, settings.out);
  if (action == "import") return importStore(settings.store, settings.in);
  if (action == "stats") return storeStats(settings.store, settings.json);
  if (action == "prune") return pruneStore(settings.store, settings.older_than, settings.keep);
  throw InvalidArgument("store", "unknown subcommand '" + action + "'; expects export, import, stats or prune");
}

}  // namespace decant::cli
