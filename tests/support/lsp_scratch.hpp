// A scratch folder of task files for the language server's tests, removed at the end of the
// test: files written into it and their file:// URIs, on the canonical path the server uses.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tools/lsp/text.hpp"

namespace coplan::lsp_testing {

struct ScratchDir {
  std::filesystem::path root;
  ScratchDir() {
    namespace fs = std::filesystem;
    root = fs::temp_directory_path() /
           ("coplan-lsp-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->test_suite_name() + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root);
    fs::create_directories(root);
    root = coplan::lsp::canonical_path(root.string());
  }
  ~ScratchDir() { std::filesystem::remove_all(root); }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  // Writes `text` to `name` (folders made as needed) and returns its URI.
  std::string write(const std::string& name, const std::string& text) const {
    std::filesystem::create_directories((root / name).parent_path());
    std::ofstream(root / name) << text;
    return uri(name);
  }
  std::string uri(const std::string& name) const {
    return coplan::lsp::path_to_uri((root / name).string());
  }
  std::string path(const std::string& name) const { return (root / name).string(); }
};

}  // namespace coplan::lsp_testing
