#pragma once
// Helpers for the model tests: temporary files and assertions on ModelError's location.

#include "decant/model/model_error.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

namespace decant::test {

/// A fresh directory under the system temp folder, removed with the object.
class TempDir {
public:
  TempDir() {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("decant_model_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  /// Writes text to a file relative to the directory and returns its full path.
  std::string write(const std::string& relative, const std::string& text) const {
    const auto file = path_ / relative;
    std::filesystem::create_directories(file.parent_path());
    std::ofstream(file) << text;
    return file.string();
  }
  /// Full path of the directory.
  std::string path() const { return path_.string(); }

private:
  std::filesystem::path path_;
};

/// Runs f, expecting a ModelError whose field contains `field` and whose message contains `reason`.
/// A line > 0 is also required when `expect_line` is set.
inline void expectModelError(const std::function<void()>& f, const std::string& field, const std::string& reason,
                             bool expect_line = true) {
  try {
    f();
    ADD_FAILURE() << "expected ModelError for field '" << field << "'";
  } catch (const ModelError& e) {
    EXPECT_NE(e.field().find(field), std::string::npos) << "field was '" << e.field() << "' in: " << e.what();
    EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
    if (expect_line) {
      EXPECT_GT(e.line(), 0) << e.what();
    }
    EXPECT_FALSE(e.file().empty());
  }
}

}  // namespace decant::test
