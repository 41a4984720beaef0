// Owns: the XML and the appended block of the .vtp documents (array layout, byte counts, offsets).
// Not here: the files' names, timing and atomic writes (snapshot.cpp).
#include "run/vtp.hpp"

#include "engine/silo_geometry.hpp"

#include <algorithm>
#include <bit>
#include <numeric>
#include <sstream>
#include <type_traits>
#include <vector>

namespace dem {
namespace {

static_assert(std::endian::native == std::endian::little, "the .vtp files declare byte_order=\"LittleEndian\"");

template <class T>
constexpr const char* vtk_type() {
  if constexpr (std::is_same_v<T, double>) return "Float64";
  else if constexpr (std::is_same_v<T, int64_t>) return "Int64";
  else if constexpr (std::is_same_v<T, int32_t>) return "Int32";
  else if constexpr (std::is_same_v<T, uint8_t>) return "UInt8";
  else static_assert(sizeof(T) == 0, "no VTK type for T");
}

// A PolyData document in the making: each array's <DataArray> element goes into the XML with its offset in
// the appended block, its bytes (a UInt64 byte count, then the values) go into the block.
class VtpDocument {
 public:
  explicit VtpDocument(const std::string& comment) {
    xml_ << "<?xml version=\"1.0\"?>\n<!-- " << comment << " -->\n"
         << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
         << "  <PolyData>\n";
  }
  void line(const std::string& text) { xml_ << text << "\n"; }  // an element tag, indented
  // attrs: extra attributes (NumberOfTuples for field data, which sits one level higher).
  template <class T>
  void array(const std::string& name, int components, const std::vector<T>& v, const std::string& attrs = "") {
    xml_ << (attrs.empty() ? "        " : "      ") << "<DataArray type=\"" << vtk_type<T>() << "\"";
    if (!name.empty()) xml_ << " Name=\"" << name << "\"";
    xml_ << " NumberOfComponents=\"" << components << "\"" << attrs << " format=\"appended\" offset=\""
         << block_.size() << "\"/>\n";
    const uint64_t bytes = v.size() * sizeof(T);
    block_.append(reinterpret_cast<const char*>(&bytes), sizeof bytes);
    block_.append(reinterpret_cast<const char*>(v.data()), bytes);
  }
  // The piece's points (x, y, 0 per point) and its cells of one kind ("Verts", "Lines"), as connectivity
  // and offsets; then the piece ends.
  void geometry(const std::vector<double>& xyz, const char* cells, const std::vector<int32_t>& connectivity,
                const std::vector<int32_t>& offsets) {
    line("      <Points>");
    array("", 3, xyz);
    line("      </Points>");
    line(std::string("      <") + cells + ">");
    array("connectivity", 1, connectivity);
    array("offsets", 1, offsets);
    line(std::string("      </") + cells + ">");
    line("    </Piece>");
  }
  std::string finish() {
    xml_ << "  </PolyData>\n  <AppendedData encoding=\"raw\">\n_";
    std::string out = xml_.str();
    out += block_;
    out += "\n  </AppendedData>\n</VTKFile>\n";
    return out;
  }

 private:
  std::ostringstream xml_;
  std::string block_;
};

template <class T>
std::vector<T> one(T v) { return {v}; }

}  // namespace

std::string particles_vtp(const ParticleArrays& p, double time, int64_t step) {
  const std::size_t n = p.size();
  std::vector<std::size_t> order(n);  // storage index of the k-th grain by id
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&p](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
  std::vector<double> xyz(3 * n), r(n), v(3 * n), omega(n);
  std::vector<int32_t> id(n), connectivity(n), offsets(n);
  std::vector<uint8_t> reinserted(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = order[k];
    xyz[3 * k] = p.x[i], xyz[3 * k + 1] = p.y[i], xyz[3 * k + 2] = 0.0;
    v[3 * k] = p.vx[i], v[3 * k + 1] = p.vy[i], v[3 * k + 2] = 0.0;
    r[k] = p.radius[i];
    omega[k] = p.omega[i];
    id[k] = p.id[i];
    reinserted[k] = p.reinserted[i];
    connectivity[k] = static_cast<int32_t>(k);
    offsets[k] = static_cast<int32_t>(k + 1);
  }
  VtpDocument doc("silodem snapshot frame: one vertex per grain, in id order; units d = rho = g = 1, each "
                  "array's unit in its name; TimeValue [sqrt(d/g)] since the orifice opened");
  doc.line("    <FieldData>");
  doc.array("TimeValue", 1, one(time), " NumberOfTuples=\"1\"");
  doc.array("step", 1, one(step), " NumberOfTuples=\"1\"");
  doc.line("    </FieldData>");
  doc.line("    <Piece NumberOfPoints=\"" + std::to_string(n) + "\" NumberOfVerts=\"" + std::to_string(n) +
           "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">");
  doc.line("      <PointData Scalars=\"radius [d]\" Vectors=\"velocity [sqrt(g d)]\">");
  doc.array("radius [d]", 1, r);
  doc.array("velocity [sqrt(g d)]", 3, v);
  doc.array("angular_velocity [sqrt(g/d)]", 1, omega);
  doc.array("id", 1, id);
  doc.array("reinserted", 1, reinserted);
  doc.line("      </PointData>");
  doc.geometry(xyz, "Verts", connectivity, offsets);
  return doc.finish();
}

std::string walls_vtp(double width, double orifice_width, double top, double hopper_angle) {
  SiloGeometry g{width, orifice_width, 0.0, true};
  g.set_hopper_angle(hopper_angle);
  const double hw = 0.5 * width, ho = 0.5 * orifice_width, h = g.hopper_top();  // h = 0: the flat base
  const std::vector<double> xyz = {-hw, top, 0, -hw, h, 0, -ho, 0, 0, ho, 0, 0, hw, h, 0, hw, top, 0};
  const std::vector<int32_t> connectivity = {0, 1, 1, 2, 3, 4, 4, 5}, offsets = {2, 4, 6, 8};
  const uint8_t base = g.hopper() ? 2 : 1;
  const std::vector<uint8_t> part = {0, base, base, 0};
  VtpDocument doc(g.hopper() ? "silodem walls: the side walls and the two hopper walls rising from the orifice edges "
                               "to the side walls, the orifice the gap between them; units d; part: 0 side wall, "
                               "2 hopper wall"
                             : "silodem walls: the side walls and the base of the silo, the orifice the gap in the base; "
                               "units d; part: 0 side wall, 1 base");
  doc.line("    <FieldData>");
  doc.array("width [d]", 1, one(width), " NumberOfTuples=\"1\"");
  doc.array("orifice_width [d]", 1, one(orifice_width), " NumberOfTuples=\"1\"");
  if (g.hopper()) doc.array("hopper_angle [deg]", 1, one(hopper_angle), " NumberOfTuples=\"1\"");
  doc.line("    </FieldData>");
  doc.line("    <Piece NumberOfPoints=\"6\" NumberOfVerts=\"0\" NumberOfLines=\"4\" NumberOfStrips=\"0\" "
           "NumberOfPolys=\"0\">");
  doc.line("      <CellData Scalars=\"part\">");
  doc.array("part", 1, part);
  doc.line("      </CellData>");
  doc.geometry(xyz, "Lines", connectivity, offsets);
  return doc.finish();
}

}  // namespace dem
