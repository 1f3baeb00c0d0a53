// Replays what the fuzzers found (tests/fuzz/regressions/<target>/, one input a file) and
// the example scenes through the fuzz targets' bodies in the normal build: a fixed
// finding that comes back aborts or crashes this test.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_targets.h"

namespace shearcell::fuzz {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> files;
  if (fs::is_directory(dir))
    for (const auto& entry : fs::directory_iterator(dir))
      if (entry.is_regular_file()) files.push_back(entry.path());
  return files;
}

void replay(const std::vector<fs::path>& files, int (*target)(const std::uint8_t*, std::size_t)) {
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    std::ifstream in(file, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(target(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), 0);
  }
}

TEST(FuzzRegressions, SceneCodecInputs) {
  auto files = files_in(fs::path(SHEARCELL_FUZZ_DIR) / "regressions/scene_codec");
  for (auto& f : files_in(fs::path(SHEARCELL_SOURCE_DIR) / "api/examples")) files.push_back(f);
  ASSERT_FALSE(files.empty());
  replay(files, scene_codec_input);
}

TEST(FuzzRegressions, HttpRequestInputs) {
  const auto files = files_in(fs::path(SHEARCELL_FUZZ_DIR) / "regressions/http_request");
  if (files.empty()) GTEST_SKIP() << "no HTTP finding kept yet";
  replay(files, http_request_input);
}

}  // namespace
}  // namespace shearcell::fuzz
