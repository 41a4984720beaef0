// Owns: the VTK XML ImageData text of the derived fields (base64 binary arrays).
// Not here: which fields exist (derived_fields).
#include "analysis/fields_vti.hpp"

#include <cstdint>
#include <cstring>
#include <sstream>
#include <vector>

#include "core/io.hpp"

namespace dem::analysis {
namespace {

std::string base64(const std::vector<unsigned char>& in) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v = (uint32_t{in[i]} << 16) | (uint32_t{in[i + 1]} << 8) | in[i + 2];
    for (int s = 18; s >= 0; s -= 6) out += kAlphabet[(v >> s) & 63];
  }
  if (i < in.size()) {
    const uint32_t v = (uint32_t{in[i]} << 16) | (i + 1 < in.size() ? uint32_t{in[i + 1]} << 8 : 0);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < in.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

// VTK's binary inline encoding with header_type UInt64: base64 of (byte count, little endian) + the data.
std::string encoded(const std::vector<double>& values) {
  const uint64_t bytes = values.size() * sizeof(double);
  std::vector<unsigned char> buf(sizeof bytes + bytes);
  std::memcpy(buf.data(), &bytes, sizeof bytes);  // x86-64: little endian, as the header says
  if (bytes) std::memcpy(buf.data() + sizeof bytes, values.data(), bytes);
  return base64(buf);
}

void array(std::ostringstream& s, const std::string& name, int components, const std::vector<double>& data) {
  s << "        <DataArray type=\"Float64\" Name=\"" << name << "\" NumberOfComponents=\"" << components
    << "\" format=\"binary\">\n          " << encoded(data) << "\n        </DataArray>\n";
}

}  // namespace

std::string fields_vti(const DerivedFields& f, const DerivedFields* se) {
  const BinGrid& g = f.grid;
  std::ostringstream s;
  s.precision(17);
  const std::string extent = "0 " + std::to_string(g.nx) + " 0 " + std::to_string(g.ny) + " 0 1";
  s << "<?xml version=\"1.0\"?>\n"
    << "<!-- silodem fields.vti: the coarse-grained fields of fields.h5, one cell per bin; units d = rho = g = 1 -->\n"
    << "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
    << "  <ImageData WholeExtent=\"" << extent << "\" Origin=\"" << g.x_centre(0) - 0.5 * g.w << " "
    << g.y_centre(0) - 0.5 * g.w << " 0\" Spacing=\"" << g.w << " " << g.w << " " << g.w << "\">\n"
    << "    <Piece Extent=\"" << extent << "\">\n"
    << "      <CellData Scalars=\"v [sqrt(g d)]\" Vectors=\"velocity [sqrt(g d)]\">\n";
  for (const auto& nf : f.named()) array(s, std::string(nf.name) + " [" + nf.units + "]", 1, *nf.data);
  std::vector<double> vel(3 * g.size());
  for (std::size_t b = 0; b < g.size(); ++b) {
    vel[3 * b] = f.vx[b];
    vel[3 * b + 1] = f.vy[b];
    vel[3 * b + 2] = 0.0;
  }
  array(s, "velocity [sqrt(g d)]", 3, vel);
  if (se)
    for (const auto& nf : se->named()) array(s, std::string(nf.name) + "_se [" + nf.units + "]", 1, *nf.data);
  s << "      </CellData>\n    </Piece>\n  </ImageData>\n</VTKFile>\n";
  return s.str();
}

void write_fields_vti(const std::filesystem::path& path, const DerivedFields& f, const DerivedFields* se) {
  write_file_atomic(path, fields_vti(f, se));
}

}  // namespace dem::analysis
