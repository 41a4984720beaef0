// Owns: comparing two run folders for the bitwise-resume tests: summary.json without its timings, and every
// other output file byte for byte. Not here: running them (each test file).
#pragma once
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/io.hpp"

namespace dem::test {

// summary.json without the keys that measure wall time (any depth: "wall_seconds", "analysis.sample_seconds",
// "particle_steps_per_second", "sampling_overhead") and without "resumes" (which says the runs differ in
// being interrupted, and is checked on its own) and "started_utc" (provenance: when the session started).
inline nlohmann::json deterministic_part(nlohmann::json s) {
  if (!s.is_object()) return s;
  nlohmann::json out = nlohmann::json::object();
  for (auto& [k, v] : s.items())
    if (k.find("second") == std::string::npos && k.find("overhead") == std::string::npos && k != "resumes" &&
        k != "started_utc")
      out[k] = deterministic_part(v);
  return out;
}

inline nlohmann::json read_json(const std::filesystem::path& f) { return nlohmann::json::parse(read_file(f)); }

// Every output file (fields.h5, tables/ and snapshots/ included; the summary but its timings) is
// byte-identical between the two run dirs.
inline void expect_same_outputs(const std::filesystem::path& a, const std::filesystem::path& b) {
  namespace fs = std::filesystem;
  EXPECT_EQ(deterministic_part(read_json(a / "summary.json")), deterministic_part(read_json(b / "summary.json")));
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const auto rel = fs::relative(e.path(), a);
    if (rel.filename().string() == "summary.json") continue;
    ASSERT_TRUE(fs::exists(b / rel)) << rel;
    EXPECT_EQ(read_file(e.path()), read_file(b / rel)) << rel << " differs";
  }
}

}  // namespace dem::test
