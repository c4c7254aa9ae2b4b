// A tiny reaching experiment for the app_reach tests (evolve_run_test.cc, evolve_study_test.cc):
// population 4 (2 tournaments a round), 2 targets of 20..30 steps, so a run of a few
// tournaments takes milliseconds. Written into a scratch directory that the test removes.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace regrasp::app::testing {

/// The experiment's text; its SHA-256 (sha256sum) is kTinySha256 when `name` is "tiny".
inline std::string TinyExperimentText(const std::string& name) {
  return "format: regrasp.experiment/1\nname: " + name +
         "\nvariant: ucu\nseed: 11\ncontroller: {neurons: 4, settle_steps: 5}\n"
         "search: {population: 4, tournaments: 8}\n"
         "trials: {targets: 2, min_steps: 20, max_steps: 30}\n";
}
inline constexpr const char* kTinySha256 =
    "3dff1e625a6cf73b53ca8691b1f4a5345029424dea23c65fbfc703ca1cead1f8";

/// A gtest fixture owning scratch_, a fresh directory named after the test, removed afterwards.
class ScratchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    scratch_ = std::filesystem::temp_directory_path() /
               ("regrasp-" + std::string(info->test_suite_name()) + "-" + info->name() + "-" +
                std::to_string(::getpid()));
    std::filesystem::remove_all(scratch_);
    std::filesystem::create_directories(scratch_);
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(scratch_, ec);
  }
  /// Writes the tiny experiment named `name` to scratch_/<file> and returns its path.
  std::string WriteTiny(const std::string& file, const std::string& name = "tiny") const {
    const std::filesystem::path path = scratch_ / file;
    std::ofstream(path, std::ios::binary) << TinyExperimentText(name);
    return path.string();
  }
  std::filesystem::path scratch_;
};

}  // namespace regrasp::app::testing
