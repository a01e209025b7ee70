#pragma once
// A fresh folder for the running GoogleTest test (header-only; tests only).

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace evbatch::testing {

// <system temp>/<prefix>-<pid>-<test name>, emptied: unique per process and test, so parallel
// ctest runs never share one. The caller removes it in TearDown.
inline std::filesystem::path fresh_test_dir(const std::string& prefix) {
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      (prefix + "-" + std::to_string(::getpid()) + "-" + (test != nullptr ? test->name() : "none"));
  std::filesystem::remove_all(dir);
  return dir;
}

}  // namespace evbatch::testing
