// Owns: a study config's [study.sweeps]: reading its entries, checking each key (known, not set by the study) and
// value (type, range), the values' labels and TOML texts. Not here: the cases they make (study.cpp), the key table.
#pragma once
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "ensemble/study.hpp"

namespace dem {

// Reads [study.sweeps]: `"contact.mu_p" = [0.1, 0.2]` (or its dotted form contact.mu_p = [...]), in key order. Each
// value is applied to a copy of `base` to check it. Throws ConfigError "<where>: [study.sweeps] ..." naming the key.
std::vector<StudySweep> read_sweeps(const toml::table& sweeps, const SimConfig& base, const std::string& where);

// Sets cfg's `key` to v (ConfigError "<where>: ..." naming the key when the value does not fit it).
void apply_sweep_value(SimConfig& cfg, const std::string& key, const SweepValue& v, const std::string& where);

// cfg's value of `key` as a sweep value (its label, its TOML text).
SweepValue sweep_value_of(const SimConfig& cfg, const std::string& key);

}  // namespace dem
