// Owns: the HDF5 C-API calls for fields.h5 (a thin RAII layer, attributes, datasets, error mapping).
// Not here: the content's arithmetic.
#include "analysis/fields_h5.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <hdf5_hl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>

#include "core/config.hpp"
#include "core/provenance.hpp"
#include "core/io.hpp"

namespace dem::analysis {
namespace {

constexpr const char* kFormat = "silodem-fields-1";

struct Id {  // closes an HDF5 handle with the matching H5*close
  hid_t id = -1;
  herr_t (*close)(hid_t) = nullptr;
  Id(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  ~Id() { if (id >= 0 && close) close(id); }
  operator hid_t() const { return id; }
};

// Silences HDF5's own error printing while a file is read or written; our messages name the file.
struct QuietHdf5 {
  H5E_auto2_t func = nullptr;
  void* data = nullptr;
  QuietHdf5() {
    // No HDF5 clean-up at exit: after a failed write (a full disk) the file cannot be closed, and the library's
    // exit handler crashes closing it again (SIGSEGV in H5F__close_cb, exit 139 instead of the error's exit 1).
    // Every file here is closed explicitly, so the handler has nothing else to do.
    static const herr_t no_atexit = H5dont_atexit();
    (void)no_atexit;
    H5Eget_auto2(H5E_DEFAULT, &func, &data);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func, data); }
};

// ---- writing ----
// Object creation property lists without modification times, so the same sums give the same bytes
// (a resumed run's fields.h5 equals the uninterrupted one's).
struct Writer {
  std::string file;
  Id dcpl{H5Pcreate(H5P_DATASET_CREATE), H5Pclose};
  Id gcpl{H5Pcreate(H5P_GROUP_CREATE), H5Pclose};
  explicit Writer(std::string f) : file(std::move(f)) {
    H5Pset_obj_track_times(dcpl, false);
    H5Pset_obj_track_times(gcpl, false);
  }
  hid_t group(hid_t loc, const char* name) const {
    const hid_t g = H5Gcreate2(loc, name, H5P_DEFAULT, gcpl, H5P_DEFAULT);
    if (g < 0) throw OutputError(file + ": HDF5 write failed (group " + name + ")");
    return g;
  }
  void check(herr_t st, const std::string& what) const {
    if (st < 0) throw OutputError(file + ": HDF5 write failed (" + what + ")");
  }
  void attr_double(hid_t loc, const char* name, double v) const {
    Id sp(H5Screate(H5S_SCALAR), H5Sclose);
    Id a(H5Acreate2(loc, name, H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    check(a.id < 0 ? -1 : H5Awrite(a, H5T_NATIVE_DOUBLE, &v), name);
  }
  void attr_int(hid_t loc, const char* name, int64_t v) const {
    Id sp(H5Screate(H5S_SCALAR), H5Sclose);
    Id a(H5Acreate2(loc, name, H5T_STD_I64LE, sp, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    check(a.id < 0 ? -1 : H5Awrite(a, H5T_NATIVE_INT64, &v), name);
  }
  void attr_string(hid_t loc, const char* name, const std::string& v) const {
    Id t(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(t, H5T_VARIABLE);
    H5Tset_cset(t, H5T_CSET_UTF8);
    Id sp(H5Screate(H5S_SCALAR), H5Sclose);
    Id a(H5Acreate2(loc, name, t, sp, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    const char* p = v.c_str();
    check(a.id < 0 ? -1 : H5Awrite(a, t, &p), name);
  }
  void dataset(hid_t loc, const char* name, const double* data, std::initializer_list<hsize_t> dims,
               const char* units = nullptr) const {
    std::vector<hsize_t> d(dims);
    Id sp(H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr), H5Sclose);
    Id ds(H5Dcreate2(loc, name, H5T_IEEE_F64LE, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
    check(ds.id < 0 ? -1 : H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), name);
    if (units) attr_string(ds, "units", units);
  }
};

// ---- reading ----
struct Reader {
  std::string file;
  [[noreturn]] void fail(const std::string& what) const {
    throw ConfigError(file + ": not a readable silodem fields.h5 (missing, truncated or corrupt): " + what);
  }
  double attr_double(hid_t loc, const char* name) const {
    double v = 0;
    Id a(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
    if (a.id < 0 || H5Aread(a, H5T_NATIVE_DOUBLE, &v) < 0) fail(std::string("attribute ") + name);
    return v;
  }
  int64_t attr_int(hid_t loc, const char* name) const {
    int64_t v = 0;
    Id a(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
    if (a.id < 0 || H5Aread(a, H5T_NATIVE_INT64, &v) < 0) fail(std::string("attribute ") + name);
    return v;
  }
  std::string attr_string(hid_t loc, const char* name) const {
    Id a(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
    if (a.id < 0) fail(std::string("attribute ") + name);
    Id t(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(t, H5T_VARIABLE);
    H5Tset_cset(t, H5T_CSET_UTF8);
    char* p = nullptr;
    if (H5Aread(a, t, &p) < 0 || !p) fail(std::string("attribute ") + name);
    std::string s(p);
    H5free_memory(p);
    return s;
  }
  std::vector<double> dataset(hid_t loc, const char* name, std::initializer_list<hsize_t> expect) const {
    Id ds(H5Dopen2(loc, name, H5P_DEFAULT), H5Dclose);
    if (ds.id < 0) fail(std::string("dataset ") + name);
    Id sp(H5Dget_space(ds), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(sp);
    std::vector<hsize_t> dims(rank > 0 ? rank : 0);
    if (rank != static_cast<int>(expect.size()) || H5Sget_simple_extent_dims(sp, dims.data(), nullptr) < 0 ||
        !std::equal(dims.begin(), dims.end(), expect.begin()))
      fail(std::string("dataset ") + name + " has the wrong shape");
    std::size_t n = 1;
    for (hsize_t d : dims) n *= d;
    std::vector<double> out(n);
    if (H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
      fail(std::string("dataset ") + name + " cannot be read");
    return out;
  }
};

void fsync_path(const std::filesystem::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw OutputError(p.string() + ": cannot reopen to flush");
  const int st = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (st != 0) throw OutputError(p.string() + ": cannot flush: " + std::strerror(err));
}

// ---- the file's parts ----
void write_root_attributes(const Writer& w, hid_t f, const StoredFields& st) {
  const BinGrid& g = st.acc.grid;
  w.attr_string(f, "format", kFormat);
  w.attr_string(f, "units", "non-dimensional: d = rho = g = 1 (lengths [d], velocities [sqrt(g d)], "
                            "stresses [rho g d], rates [sqrt(g/d)]); datasets are (y, x) row-major");
  w.attr_double(f, "bin_width", g.w);
  w.attr_int(f, "k_min", g.k_min);
  w.attr_int(f, "nx", g.nx);
  w.attr_int(f, "l_min", g.l_min);
  w.attr_int(f, "ny", g.ny);
  w.attr_double(f, "width", g.width);
  w.attr_double(f, "orifice_width", g.orifice_width);
  w.attr_double(f, "exit_depth", g.exit_depth);
  if (g.hopper_angle > 0.0) w.attr_double(f, "hopper_angle", g.hopper_angle);  // absent: the flat base
  w.attr_double(f, "diameter", st.params.diameter);
  w.attr_double(f, "density", st.params.density);
  w.attr_double(f, "gravity", st.params.gravity);
  w.attr_int(f, "min_samples", st.params.min_samples);
  w.attr_int(f, "samples", st.acc.samples);
  w.attr_int(f, "members", st.members);
  w.attr_string(f, "config", st.config_toml);
  // Build-stable provenance only (no host, time or command line): the same sums give the same bytes.
  for (const auto& [key, value] : build_fields()) w.attr_string(f, key.c_str(), value);
  w.attr_string(f, "kernel", st.kernel);
}

// /x and /y, made HDF5 dimension scales and attached to every gridded dataset (dimension order y, x), so h5py,
// xarray and HDFView name the axes without help.
class Scales {
 public:
  Scales(const Writer& w, hid_t f, const BinGrid& g)
      : w_(w), written_(write_centres(w, f, g)), xs_(H5Dopen2(f, "x", H5P_DEFAULT), H5Dclose),
        ys_(H5Dopen2(f, "y", H5P_DEFAULT), H5Dclose) {
    w.check(xs_.id < 0 ? -1 : H5DSset_scale(xs_, "x"), "dimension scale x");
    w.check(ys_.id < 0 ? -1 : H5DSset_scale(ys_, "y"), "dimension scale y");
  }
  void attach(hid_t loc, const char* name, unsigned y_dim) const {
    Id ds(H5Dopen2(loc, name, H5P_DEFAULT), H5Dclose);
    w_.check(ds.id < 0 ? -1 : H5DSattach_scale(ds, ys_, y_dim), std::string("attach y to ") + name);
    w_.check(H5DSattach_scale(ds, xs_, y_dim + 1), std::string("attach x to ") + name);
    w_.check(H5DSset_label(ds, y_dim, "y"), std::string("label ") + name);
    w_.check(H5DSset_label(ds, y_dim + 1, "x"), std::string("label ") + name);
  }

 private:
  static bool write_centres(const Writer& w, hid_t f, const BinGrid& g) {
    const hsize_t ny = static_cast<hsize_t>(g.ny), nx = static_cast<hsize_t>(g.nx);
    std::vector<double> xs(nx), ys(ny);
    for (int ix = 0; ix < g.nx; ++ix) xs[ix] = g.x_centre(ix);
    for (int iy = 0; iy < g.ny; ++iy) ys[iy] = g.y_centre(iy);
    w.dataset(f, "x", xs.data(), {nx}, "d");
    w.dataset(f, "y", ys.data(), {ny}, "d");
    return true;
  }
  const Writer& w_;
  bool written_;  // /x and /y exist before xs_ and ys_ open them (members initialise in this order)
  Id xs_, ys_;
};

// /<group>/<name> (ny, nx) with its units for every field of `fields` (the fields, or their standard errors).
void write_field_group(const Writer& w, hid_t f, const Scales& sc, const char* group, const DerivedFields& fields) {
  const hsize_t ny = static_cast<hsize_t>(fields.grid.ny), nx = static_cast<hsize_t>(fields.grid.nx);
  Id grp(w.group(f, group), H5Gclose);
  for (const auto& nf : fields.named()) {
    w.dataset(grp, nf.name, nf.data->data(), {ny, nx}, nf.units);
    sc.attach(grp, nf.name, 0);
  }
}

void write_accumulators(const Writer& w, hid_t f, const Scales& sc, const CgAccumulators& acc) {
  const hsize_t ny = static_cast<hsize_t>(acc.grid.ny), nx = static_cast<hsize_t>(acc.grid.nx);
  Id grp(w.group(f, "accumulators"), H5Gclose);
  for (int k = 0; k < CgAccumulators::kNumScalar; ++k) {
    w.dataset(grp, CgAccumulators::kScalarNames[k], acc.scalar_array(k).data(), {ny, nx});
    sc.attach(grp, CgAccumulators::kScalarNames[k], 0);
  }
  w.dataset(grp, "stream_quadrants", acc.quad_array().data(), {ny, nx, static_cast<hsize_t>(kQuadPerBin)});
  sc.attach(grp, "stream_quadrants", 0);
}

// The per-member fields /members/<name> (M, ny, nx) kept for the tables' errors, read and written as one list.
constexpr std::array kMemberFields = {std::pair{"v", &MemberFields::v}, std::pair{"P", &MemberFields::P},
                                      std::pair{"gammadot", &MemberFields::gammadot},
                                      std::pair{"I", &MemberFields::I}, std::pair{"phi", &MemberFields::phi}};

void write_members(const Writer& w, hid_t f, const Scales& sc, const StoredFields& st) {
  const hsize_t ny = static_cast<hsize_t>(st.acc.grid.ny), nx = static_cast<hsize_t>(st.acc.grid.nx);
  Id grp(w.group(f, "members"), H5Gclose);
  const hsize_t m = st.member_fields.size();
  std::vector<double> buf;
  for (auto [name, field] : kMemberFields) {
    buf.clear();
    for (const auto& mf : st.member_fields) buf.insert(buf.end(), (mf.*field).begin(), (mf.*field).end());
    w.dataset(grp, name, buf.data(), {m, ny, nx});
    sc.attach(grp, name, 1);
  }
  w.dataset(grp, "discharge_rate", st.member_discharge_rates.data(), {st.member_discharge_rates.size()});
}

void write_groups(const Writer& w, hid_t f, const Scales& sc, const StoredFields& st, const DerivedFields& derived) {
  write_field_group(w, f, sc, "fields", derived);
  write_accumulators(w, f, sc, st.acc);
  if (st.members > 1) {
    write_members(w, f, sc, st);
    if (st.field_se) write_field_group(w, f, sc, "fields_se", *st.field_se);
  }
}

}  // namespace

void write_fields_h5(const std::filesystem::path& path, const StoredFields& st, const DerivedFields& derived) {
  QuietHdf5 quiet;
  const std::filesystem::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  Writer w(path.string());
  try {
    Id f(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (f.id < 0) throw OutputError(path.string() + ": cannot create " + tmp.string());
    write_root_attributes(w, f, st);
    const Scales sc(w, f, st.acc.grid);  // open until after the flush
    write_groups(w, f, sc, st, derived);
    if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) throw OutputError(path.string() + ": HDF5 flush failed");
  } catch (...) {
    std::filesystem::remove(tmp);
    throw;
  }
  try {
    fsync_path(tmp);
  } catch (...) {
    std::filesystem::remove(tmp);  // never a half-written temporary beside the results
    throw;
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    std::filesystem::remove(tmp);
    throw OutputError(path.string() + ": cannot rename into place");
  }
}

namespace {

BinGrid read_grid(const Reader& r, hid_t f) {
  BinGrid g;
  g.w = r.attr_double(f, "bin_width");
  g.k_min = static_cast<int>(r.attr_int(f, "k_min"));
  g.nx = static_cast<int>(r.attr_int(f, "nx"));
  g.l_min = static_cast<int>(r.attr_int(f, "l_min"));
  g.ny = static_cast<int>(r.attr_int(f, "ny"));
  g.width = r.attr_double(f, "width");
  g.orifice_width = r.attr_double(f, "orifice_width");
  g.exit_depth = r.attr_double(f, "exit_depth");
  g.hopper_angle = H5Aexists(f, "hopper_angle") > 0 ? r.attr_double(f, "hopper_angle") : 0.0;
  if (!(g.w > 0) || g.nx <= 0 || g.ny <= 0 || g.nx > (1 << 20) || g.ny > (1 << 20)) r.fail("implausible grid");
  return g;
}

void read_accumulators(const Reader& r, hid_t f, CgAccumulators& acc) {
  const hsize_t ny = static_cast<hsize_t>(acc.grid.ny), nx = static_cast<hsize_t>(acc.grid.nx);
  Id grp(H5Gopen2(f, "accumulators", H5P_DEFAULT), H5Gclose);
  if (grp.id < 0) r.fail("group accumulators");
  for (int k = 0; k < CgAccumulators::kNumScalar; ++k)
    acc.set_scalar_array(k, r.dataset(grp, CgAccumulators::kScalarNames[k], {ny, nx}));
  acc.set_quad_array(r.dataset(grp, "stream_quadrants", {ny, nx, static_cast<hsize_t>(kQuadPerBin)}));
}

void read_members(const Reader& r, hid_t f, StoredFields& st) {
  const hsize_t ny = static_cast<hsize_t>(st.acc.grid.ny), nx = static_cast<hsize_t>(st.acc.grid.nx);
  Id grp(H5Gopen2(f, "members", H5P_DEFAULT), H5Gclose);
  if (grp.id < 0) r.fail("group members");
  const hsize_t m = static_cast<hsize_t>(st.members);
  st.member_fields.resize(m);
  for (auto [name, field] : kMemberFields) {
    const std::vector<double> all = r.dataset(grp, name, {m, ny, nx});
    for (hsize_t k = 0; k < m; ++k)
      (st.member_fields[k].*field).assign(all.begin() + k * ny * nx, all.begin() + (k + 1) * ny * nx);
  }
  st.member_discharge_rates = r.dataset(grp, "discharge_rate", {m});
}

// /fields_se of a merge; none in a merge written before it existed (its re-analysis then writes none either).
void read_field_se(const Reader& r, hid_t f, StoredFields& st) {
  if (H5Lexists(f, "fields_se", H5P_DEFAULT) <= 0) return;
  const hsize_t ny = static_cast<hsize_t>(st.acc.grid.ny), nx = static_cast<hsize_t>(st.acc.grid.nx);
  Id grp(H5Gopen2(f, "fields_se", H5P_DEFAULT), H5Gclose);
  if (grp.id < 0) r.fail("group fields_se");
  DerivedFields se;
  se.grid = st.acc.grid;
  se.samples = st.acc.samples;
  const auto names = se.named();
  const auto arrays = se.named_arrays();
  for (std::size_t k = 0; k < names.size(); ++k)
    *arrays[k] = r.dataset(grp, names[k].name, {ny, nx});
  st.field_se = std::move(se);
}

}  // namespace

StoredFields read_fields_h5(const std::filesystem::path& path) {
  QuietHdf5 quiet;
  Reader r{path.string()};
  if (!std::filesystem::exists(path)) r.fail("no such file");
  Id f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (f.id < 0) r.fail("not an HDF5 file");
  if (r.attr_string(f, "format") != kFormat) r.fail("format is not " + std::string(kFormat));
  StoredFields st;
  const BinGrid g = read_grid(r, f);
  st.params.diameter = r.attr_double(f, "diameter");
  st.params.density = r.attr_double(f, "density");
  st.params.gravity = r.attr_double(f, "gravity");
  st.params.min_samples = r.attr_int(f, "min_samples");
  st.members = r.attr_int(f, "members");
  st.config_toml = r.attr_string(f, "config");
  st.kernel = H5Aexists(f, "kernel") > 0 ? r.attr_string(f, "kernel") : "";  // files before provenance lack it
  st.acc.reset(g);
  st.acc.samples = r.attr_int(f, "samples");
  read_accumulators(r, f, st.acc);
  if (st.members > 1) {
    read_members(r, f, st);
    read_field_se(r, f, st);
  }
  return st;
}

}  // namespace dem::analysis
