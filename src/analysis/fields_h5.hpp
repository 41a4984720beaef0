// Owns: fields.h5, written atomically (temporary name, fsync, rename) and read back with every failure
// reported as a ConfigError naming the file. Not here: what the fields mean (derived_fields, README).
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "analysis/cg_accumulators.hpp"
#include "analysis/derived_fields.hpp"
#include "analysis/tables.hpp"

namespace dem::analysis {

// What `analyze` needs to recompute everything: the raw sums, the field parameters and, for a merged
// ensemble, each member's per-bin fields (for the standard errors) and discharge rate.
struct StoredFields {
  CgAccumulators acc;
  FieldParams params;
  std::string config_toml;                     // the resolved config of the run (or of member 0)
  std::string kernel;                          // the contact kernel that made the sums ("a, b" if members differ)
  int64_t members = 1;
  std::vector<MemberFields> member_fields;     // written and read only when members > 1
  std::vector<double> member_discharge_rates;  // [grains per unit time], when members > 1
  // Every field's standard error over the members (field_errors.hpp), when members > 1; none in a merge written
  // before fields_se existed.
  std::optional<DerivedFields> field_se;
};

// Layout: root attributes (format, units, bin_width, k_min, nx, l_min, ny, width, orifice_width,
// exit_depth, hopper_angle (only when > 0: a hopper's bins centred below its walls are NaN), diameter, density, gravity, min_samples, samples, members, config; the build-stable provenance
// silodem_version, git_commit, compiler and the contact kernel); /x (nx) and /y (ny) bin
// centres, HDF5 dimension scales attached (with labels y, x) to every gridded dataset below; /fields/<name> (ny, nx) with a `units` attribute; /accumulators/<sum> (ny, nx) and
// /accumulators/stream_quadrants (ny, nx, 72); for members > 1, /members/{v,P,gammadot,I,phi} (M, ny, nx),
// /members/discharge_rate (M) and /fields_se/<name> (ny, nx), every field's standard error over the members
// (field_se; the same names and units as /fields, NaN where fewer than 2 members have the bin).
void write_fields_h5(const std::filesystem::path& path, const StoredFields& stored, const DerivedFields& derived);
StoredFields read_fields_h5(const std::filesystem::path& path);

}  // namespace dem::analysis
