// Owns: KeySpec, one row of the config key table, and key_table(), for the two files that walk it: config.cpp
// (parsing, the range check, to_toml) and config_keys.cpp (the listing). Not here: the rows (config_table.cpp).
#pragma once
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "core/config.hpp"
#include "core/config_keys.hpp"

namespace dem::config_detail {

using Member = std::variant<double SimConfig::*, int64_t SimConfig::*, bool SimConfig::*,
                            std::string SimConfig::*>;

struct KeySpec {
  const char* name;  // "section.key"
  Member member;
  double lo, hi;     // range for numbers, both ends included unless `ends` says otherwise
  const char* unit;  // d = rho = g = 1 units, "steps", "1" (dimensionless), "bool", "name"
  const char* meaning;
  RangeEnds ends{};  // {lo_open, hi_open}: an open end excludes its bound
};

constexpr RangeEnds kBelowHi{false, true};  // lo <= value < hi

// Every key, in file order: the one list parsing, --set, the listing and to_toml() walk.
const std::vector<KeySpec>& key_table();

}  // namespace dem::config_detail
