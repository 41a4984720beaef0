// Owns: `silodem config keys [--json | --markdown]`: every config key with its type, default, unit, allowed range
// and meaning, from the parser's own table (core/config_keys.hpp); --markdown is docs/MODEL.md's parameter table
// (docs/tools/param_table.py). Not here: the table.
#include <cmath>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli/cli.hpp"
#include "core/config_keys.hpp"

namespace dem::cli {
namespace {

// As the parser checks it: "[0, 90)" (core/config_keys.hpp range_text); "-" for a bool or string key.
std::string range_cell(const ConfigKeyInfo& k) { return std::isnan(k.lo) ? "-" : range_text(k.lo, k.hi, k.ends); }

// A table cell: a "|" would end the cell, so it is escaped.
std::string markdown_cell(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

// Numbers as %g (so 40, not the table's 4e+01), strings as code; bools and integers as the table has them.
std::string markdown_default(const ConfigKeyInfo& k) {
  if (k.type == "string") return "`" + k.default_value + "`";
  if (k.type != "float") return k.default_value;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", std::stod(k.default_value));
  return buf;
}

void print_markdown(const std::vector<ConfigKeyInfo>& all) {
  std::printf("| key | type | default | unit | range | meaning |\n|---|---|---|---|---|---|\n");
  for (const auto& k : all)
    std::printf("| `%s` | %s | %s | %s | %s | %s |\n", k.name.c_str(), k.type.c_str(), markdown_default(k).c_str(),
                markdown_cell(k.unit).c_str(), range_cell(k).c_str(), markdown_cell(k.meaning).c_str());
}

}  // namespace

void register_config(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("config", "Inspect the config format");
  cmd->require_subcommand(1);
  auto* keys = cmd->add_subcommand("keys", "List every config key: type, default, unit, allowed range, meaning");
  auto json = std::make_shared<bool>(false);
  auto markdown = std::make_shared<bool>(false);
  auto* json_flag =
      keys->add_flag("--json", *json,
                     "one JSON array of {name, section, key, type, default, unit, min, max, min_exclusive, "
                     "max_exclusive, meaning}");
  keys->add_flag("--markdown", *markdown, "one Markdown table (docs/MODEL.md's parameter table)")->excludes(json_flag);
  keys->callback([=, &action] {
    action = [=] {
      const auto all = config_key_table();
      if (*json) {
        nlohmann::json out = nlohmann::json::array();
        for (const auto& k : all) {
          const auto dot = k.name.find('.');
          nlohmann::json e = {{"name", k.name},       {"section", k.name.substr(0, dot)},
                              {"key", k.name.substr(dot + 1)}, {"type", k.type},
                              {"unit", k.unit},       {"meaning", k.meaning}};
          if (k.type == "float") e["default"] = std::stod(k.default_value);
          else if (k.type == "integer") e["default"] = std::stoll(k.default_value);
          else if (k.type == "bool") e["default"] = k.default_value == "true";
          else e["default"] = k.default_value;
          e["min"] = std::isnan(k.lo) ? nlohmann::json(nullptr) : nlohmann::json(k.lo);
          e["max"] = std::isnan(k.hi) ? nlohmann::json(nullptr) : nlohmann::json(k.hi);
          e["min_exclusive"] = k.ends.lo_open;  // the range's open ends: silo.hopper_angle is [0, 90)
          e["max_exclusive"] = k.ends.hi_open;
          out.push_back(e);
        }
        std::printf("%s\n", out.dump(2).c_str());
      } else if (*markdown) {
        print_markdown(all);
      } else {
        std::printf("%-30s %-8s %-12s %-10s %-18s %s\n", "key", "type", "default", "unit", "range", "meaning");
        for (const auto& k : all)
          std::printf("%-30s %-8s %-12s %-10s %-18s %s\n", k.name.c_str(), k.type.c_str(), k.default_value.c_str(),
                      k.unit.c_str(), range_cell(k).c_str(), k.meaning.c_str());
      }
      return kExitOk;
    };
  });
}

}  // namespace dem::cli
