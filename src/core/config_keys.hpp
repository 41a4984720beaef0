// Owns: the public listing of every config key (`silodem config keys`), read from the same table the parser
// uses (core/config.cpp), so the listing cannot drift from what is accepted. Not here: parsing.
#pragma once
#include <string>
#include <vector>

namespace dem {

struct ConfigKeyInfo {
  std::string name;           // "section.key"
  std::string type;           // float, integer, bool, string
  std::string default_value;  // as TOML would write it (strings unquoted)
  std::string unit;           // d = rho = g = 1 units, "steps", "1", "bool", "name"
  double lo, hi;              // allowed range (inclusive; NaN for bool and string keys)
  std::string meaning;
};

std::vector<ConfigKeyInfo> config_key_table();

}  // namespace dem
