// Owns: the public listing of every config key (`silodem config keys`), read from the same table the parser
// uses (core/config.cpp), so the listing cannot drift from what is accepted. Not here: parsing.
#pragma once
#include <string>
#include <vector>

namespace dem {

// Which ends of a key's range are open (exclude their bound): silo.hopper_angle is [0, 90).
struct RangeEnds {
  bool lo_open = false, hi_open = false;
};

struct ConfigKeyInfo {
  std::string name;           // "section.key"
  std::string type;           // float, integer, bool, string
  std::string default_value;  // as TOML would write it (strings unquoted)
  std::string unit;           // d = rho = g = 1 units, "steps", "1", "bool", "name"
  double lo, hi;              // allowed range (NaN for bool and string keys), its ends as `ends` says
  std::string meaning;
  RangeEnds ends;
};

std::vector<ConfigKeyInfo> config_key_table();
// A range as the parser checks it: "[0, 90)" (an open end in round brackets), numbers as %g.
std::string range_text(double lo, double hi, RangeEnds ends);

}  // namespace dem
