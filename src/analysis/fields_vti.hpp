// Owns: fields.vti, the derived fields as VTK ImageData (XML, one cell per bin) for ParaView, written
// beside fields.h5. Not here: the fields' arithmetic (derived_fields), fields.h5 (fields_h5).
#pragma once
#include <filesystem>
#include <string>

#include "analysis/derived_fields.hpp"

namespace dem::analysis {

// One ImageData piece: cells = bins (x fastest, as fields.h5's (y, x) row-major), origin at the lower-left
// bin corner, spacing the bin width, z one cell thick. Cell data: every field of DerivedFields::named(),
// named "<name> [<units>]" (Float64, NaN where untrusted), and "velocity [sqrt(g d)]" (vx, vy, 0) for glyphs
// and stream tracers. Arrays are base64 binary (UInt64 headers), so NaN survives. Written atomically.
// se (a merge's standard errors, field_errors.hpp): after those, "<name>_se [<units>]" for each of its fields.
std::string fields_vti(const DerivedFields& f, const DerivedFields* se = nullptr);
void write_fields_vti(const std::filesystem::path& path, const DerivedFields& f, const DerivedFields* se = nullptr);

}  // namespace dem::analysis
