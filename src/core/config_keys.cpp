// Owns: config_key_table() and range_text() (config_keys.hpp): the key table as `silodem config keys` lists it,
// defaults written as TOML would. Not here: the table (config_table.cpp), the command (cli/config_keys.cpp).
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>

#include "core/config_keys.hpp"
#include "core/config_table.hpp"

namespace dem {

using config_detail::key_table;

std::string range_text(double lo, double hi, RangeEnds ends) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%c%g, %g%c", ends.lo_open ? '(' : '[', lo, hi, ends.hi_open ? ')' : ']');
  return buf;
}

std::vector<ConfigKeyInfo> config_key_table() {
  const SimConfig defaults;
  std::vector<ConfigKeyInfo> out;
  for (const auto& k : key_table()) {
    ConfigKeyInfo info{k.name, "", "", k.unit, k.lo, k.hi, k.meaning, k.ends};
    std::visit(
        [&](auto member) {
          using T = std::remove_cvref_t<decltype(defaults.*member)>;
          std::ostringstream v;
          if constexpr (std::is_same_v<T, double>) {
            info.type = "float";
            const double d = defaults.*member;
            for (int digits = 1; digits <= 17; ++digits) {  // the shortest text that reads back exactly
              std::ostringstream t;
              t.precision(digits);
              t << d;
              if (std::stod(t.str()) == d || digits == 17) {
                v << t.str();
                break;
              }
            }
          } else if constexpr (std::is_same_v<T, int64_t>) {
            info.type = "integer";
            v << defaults.*member;
          } else if constexpr (std::is_same_v<T, bool>) {
            info.type = "bool";
            v << (defaults.*member ? "true" : "false");
          } else {
            info.type = "string";
            v << defaults.*member;
          }
          info.default_value = v.str();
        },
        k.member);
    if (info.type == "bool" || info.type == "string") info.lo = info.hi = std::numeric_limits<double>::quiet_NaN();
    out.push_back(std::move(info));
  }
  return out;
}

}  // namespace dem
