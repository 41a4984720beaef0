// Owns: the layering check over the include graph: every #include "layer/file.hpp" in src/ and kernels/
// points to the same or an earlier layer, names a file that exists, and the engine layers use no HDF5/CLI11/JSON.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

// The layers, lowest first; a file may include only its own layer and those before it (docs/HACKING.md).
constexpr std::array<const char*, 8> kLayers = {"core", "engine", "kernels", "sim", "run", "analysis", "ensemble", "cli"};

// Layer index of a path relative to the include roots ("engine/particles.hpp"), or -1.
int layer_of(const std::string& rel) {
  const auto slash = rel.find('/');
  if (slash == std::string::npos) return -1;
  const std::string head = rel.substr(0, slash);
  for (std::size_t i = 0; i < kLayers.size(); ++i)
    if (head == kLayers[i]) return static_cast<int>(i);
  return -1;
}

struct Violation {
  std::string file, include, why;
};

// Checks one file's quoted includes; `rel` is the file's path relative to its include root.
std::vector<Violation> check_file(const std::string& rel, const std::vector<std::string>& quoted,
                                  const std::vector<std::string>& angled, const fs::path& src, const fs::path& root) {
  std::vector<Violation> out;
  const int own = layer_of(rel);
  if (own < 0) return {{rel, "", "file is in no layer folder"}};
  for (const auto& inc : quoted) {
    const int target = layer_of(inc);
    if (target < 0)
      out.push_back({rel, inc, "include does not read \"layer/file.hpp\""});
    else if (target > own)
      out.push_back({rel, inc, std::string("layer ") + kLayers[own] + " includes later layer " + kLayers[target]});
    else if (!fs::exists(src / inc) && !fs::exists(root / inc))
      out.push_back({rel, inc, "included file does not exist"});
  }
  // The engine side (core .. sim) is plain C++ with OpenMP and toml++: no HDF5, CLI11 or JSON.
  if (own <= 3)
    for (const auto& inc : angled)
      if (inc.rfind("nlohmann/", 0) == 0 || inc.rfind("CLI/", 0) == 0 || inc.rfind("hdf5", 0) == 0 ||
          inc.rfind("H5", 0) == 0)
        out.push_back({rel, inc, std::string("layer ") + kLayers[own] + " must not use HDF5, CLI11 or JSON"});
  return out;
}

void read_includes(const fs::path& file, std::vector<std::string>& quoted, std::vector<std::string>& angled) {
  static const std::regex re(R"(^\s*#\s*include\s*([<"])([^>"]+)[>"])");
  std::ifstream in(file);
  std::string line;
  std::smatch m;
  while (std::getline(in, line))
    if (std::regex_search(line, m, re)) (m[1] == "\"" ? quoted : angled).push_back(m[2]);
}

TEST(IncludeGraph, EveryIncludePointsToTheSameOrAnEarlierLayer) {
  const fs::path root = SILODEM_SOURCE_DIR;
  const fs::path src = root / "src";
  std::vector<Violation> all;
  int files = 0, includes = 0;
  auto scan = [&](const fs::path& base, const fs::path& dir) {
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      const auto ext = e.path().extension();
      if (!e.is_regular_file() || (ext != ".cpp" && ext != ".hpp")) continue;
      std::vector<std::string> quoted, angled;
      read_includes(e.path(), quoted, angled);
      ++files;
      includes += static_cast<int>(quoted.size());
      for (auto& v : check_file(fs::relative(e.path(), base).generic_string(), quoted, angled, src, root))
        all.push_back(std::move(v));
    }
  };
  scan(src, src);
  scan(root, root / "kernels");
  for (const auto& v : all) ADD_FAILURE() << v.file << ": #include \"" << v.include << "\": " << v.why;
  EXPECT_GT(files, 60);      // the scan saw the tree (today ~75 files) ...
  EXPECT_GT(includes, 150);  // ... and their includes
}

// The check itself can fail: an upward include, a flat include, a missing file and JSON in the engine.
TEST(IncludeGraph, CheckRefusesUpwardFlatMissingAndForbiddenIncludes) {
  const fs::path root = SILODEM_SOURCE_DIR;
  const fs::path src = root / "src";
  EXPECT_TRUE(check_file("sim/guards.cpp", {"engine/particles.hpp", "kernels/contact_kernel.hpp"}, {}, src, root).empty());
  EXPECT_EQ(check_file("engine/particles.cpp", {"run/run_driver.hpp"}, {}, src, root).size(), 1u);
  EXPECT_EQ(check_file("run/run_driver.cpp", {"analysis/cg_observer.hpp"}, {}, src, root).size(), 1u);
  EXPECT_EQ(check_file("run/run_driver.cpp", {"particles.hpp"}, {}, src, root).size(), 1u);
  EXPECT_EQ(check_file("run/run_driver.cpp", {"run/no_such_file.hpp"}, {}, src, root).size(), 1u);
  EXPECT_EQ(check_file("engine/cell_list.cpp", {}, {"nlohmann/json.hpp"}, src, root).size(), 1u);
  EXPECT_TRUE(check_file("run/run_driver.cpp", {}, {"nlohmann/json.hpp"}, src, root).empty());
  EXPECT_EQ(check_file("misc.cpp", {}, {}, src, root).size(), 1u);
}

}  // namespace
