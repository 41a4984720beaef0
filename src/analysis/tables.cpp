// Owns: the column layout of every table and the across-member statistics that fill the _se columns.
// Not here: the field arithmetic.
#include "analysis/tables.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <span>
#include <sstream>

#include "analysis/paper_quantities.hpp"
#include "core/csv.hpp"
#include "core/io.hpp"

namespace dem::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Every table: kTableDigits significant digits, NaN as "nan" (core/csv.hpp).
struct Csv : CsvWriter {
  explicit Csv(std::initializer_list<std::string_view> cols) : CsvWriter(cols, kTableDigits) {}
};

// sd/sqrt(M) of one bin's value across members.
double se_of(const std::vector<MemberFields>& members, std::vector<double> MemberFields::*field, std::size_t b) {
  std::vector<double> vals;
  vals.reserve(members.size());
  for (const auto& m : members) vals.push_back((m.*field)[b]);
  return mean_se(vals).se;
}

}  // namespace

MemberFields member_fields(const DerivedFields& f, const BinGrid& target) {
  MemberFields m;
  for (auto* v : {&m.v, &m.P, &m.gammadot, &m.I, &m.phi}) v->assign(target.size(), kNaN);
  const int rows = std::min(f.grid.ny, target.ny);
  for (int iy = 0; iy < rows; ++iy)
    for (int ix = 0; ix < target.nx; ++ix) {
      const std::size_t b = target.index(ix, iy), src = f.grid.index(ix, iy);
      m.v[b] = f.v[src];
      m.P[b] = f.P[src];
      m.gammadot[b] = f.gammadot[src];
      m.I[b] = f.I[src];
      m.phi[b] = f.phi[src];
    }
  return m;
}

namespace {

// What every table reads: the merged fields, the members, D and sqrt(g D), the central domain's columns.
struct TableInputs {
  const DerivedFields& f;
  const BinGrid& g;
  const std::vector<MemberFields>& mem;
  double D, sqrt_gD;
  std::vector<int> cols;
  explicit TableInputs(const AnalysisSet& set)
      : f(set.merged), g(set.merged.grid), mem(set.members), D(g.orifice_width),
        sqrt_gD(std::sqrt(set.params.gravity * D)), cols(central_columns(g)) {}
};

std::string outlet_table(const TableInputs& in) {  // Figs. 2, 4: the outlet row y = 0 across the central domain
  const auto& [f, g, mem, D, sqrt_gD, cols] = in;
  Csv t({"x_bar", "v_o", "v_o_se", "v_bar_o", "v_bar_o_se", "x", "vx", "vy", "n_samples"});
  const int iy = g.row_of_base();
  for (int ix : cols) {
    const std::size_t b = g.index(ix, iy);
    const double se = se_of(mem, &MemberFields::v, b);
    t.row({2.0 * g.x_centre(ix) / D, f.v[b], se, f.v[b] / sqrt_gD, se / sqrt_gD, g.x_centre(ix), f.vx[b], f.vy[b],
           f.n_samples[b]});
  }
  return t.str();
}

std::string centreline_table(const TableInputs& in) {  // Figs. 3b, 5: the centreline x_bar = 0 along y
  const auto& [f, g, mem, D, sqrt_gD, cols] = in;
  Csv t({"y", "v", "v_se", "v_bar", "P", "gammadot", "I", "v_bar_se", "P_se", "gammadot_se", "I_se", "vy", "phi",
         "mu", "n_samples"});
  const int ix = g.column_of(0.0);
  for (int iy = 0; iy < g.ny; ++iy) {
    const std::size_t b = g.index(ix, iy);
    const double v_se = se_of(mem, &MemberFields::v, b);
    t.row({g.y_centre(iy), f.v[b], v_se, f.v[b] / sqrt_gD, f.P[b], f.gammadot[b], f.I[b], v_se / sqrt_gD,
           se_of(mem, &MemberFields::P, b), se_of(mem, &MemberFields::gammadot, b), se_of(mem, &MemberFields::I, b),
           f.vy[b], f.phi[b], f.mu[b], f.n_samples[b]});
  }
  return t.str();
}

std::string inertial_profiles_table(const TableInputs& in) {  // Fig. 6: I(x_bar) in the central domain
  const auto& [f, g, mem, D, sqrt_gD, cols] = in;
  Csv t({"y", "x_bar", "I", "I_se", "v", "v_se", "x"});
  for (double y : kProfileHeights) {
    const int iy = g.row_of(y);
    if (iy < 0 || std::fabs(g.y_centre(iy) - y) > 1e-9 * g.w) continue;  // only heights that are bin centres
    for (int ix : cols) {
      const std::size_t b = g.index(ix, iy);
      t.row({g.y_centre(iy), 2.0 * g.x_centre(ix) / D, f.I[b], se_of(mem, &MemberFields::I, b), f.v[b],
             se_of(mem, &MemberFields::v, b), g.x_centre(ix)});
    }
  }
  return t.str();
}

// Figs. 7-10, S1, S2: equi-inertial curves, per member, then mean and standard error across members;
// equi_inertial.csv and (x_bar = 0) relative_velocity_centre.csv.
void equi_tables(const TableInputs& in, double gravity, std::map<std::string, std::string>& out) {
  const auto& [f, g, mem, D, sqrt_gD, cols] = in;
  std::vector<std::vector<EquiPoint>> per_member;
  for (const auto& m : mem) per_member.push_back(equi_inertial(g, m.I, m.v, gravity));
  Csv t({"I_star", "x_bar", "h_e", "h_e_se", "v_e", "v_e_se", "v_hat_e", "v_hat_e_se", "v_bar_e", "v_bar_e_se",
         "v_r", "v_r_se", "v_hat_r", "v_hat_r_se", "v_bar_r", "v_bar_r_se", "members"});
  Csv centre({"I_star", "h_e", "h_e_se", "v_hat_r", "v_hat_r_se", "v_bar_r", "v_bar_r_se", "v_r", "v_r_se",
              "members"});
  const int centre_ix = g.column_of(0.0);
  for (std::size_t s = 0; s < kIStar.size(); ++s)
    for (std::size_t c = 0; c < cols.size(); ++c) {
      MeanSe q[kEquiQuantities];
      std::vector<double> vals(per_member.size());
      for (int k = 0; k < kEquiQuantities; ++k) {
        for (std::size_t m = 0; m < per_member.size(); ++m) vals[m] = equi_get(per_member[m][s * cols.size() + c], k);
        q[k] = mean_se(vals);
      }
      t.row({kIStar[s], 2.0 * g.x_centre(cols[c]) / D, q[0].mean, q[0].se, q[1].mean, q[1].se, q[2].mean, q[2].se,
             q[3].mean, q[3].se, q[4].mean, q[4].se, q[5].mean, q[5].se, q[6].mean, q[6].se,
             static_cast<double>(q[0].n)});
      if (cols[c] == centre_ix)
        centre.row({kIStar[s], q[0].mean, q[0].se, q[5].mean, q[5].se, q[6].mean, q[6].se, q[4].mean, q[4].se,
                    static_cast<double>(q[0].n)});
    }
  out["equi_inertial.csv"] = t.str();
  out["relative_velocity_centre.csv"] = centre.str();  // Fig. 10: v_hat_r at x_bar = 0 against I*
}

std::string field_table(const TableInputs& in) {  // Fig. 3 maps and quick plots: one row per bin
  const auto& [f, g, mem, D, sqrt_gD, cols] = in;
  Csv t({"x", "y", "n_samples", "phi", "vx", "vy", "v", "P", "gammadot", "I", "mu", "x_bar", "T", "sigma_xx",
         "sigma_xy", "sigma_yx", "sigma_yy"});
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      const std::size_t b = g.index(ix, iy);
      t.row({g.x_centre(ix), g.y_centre(iy), f.n_samples[b], f.phi[b], f.vx[b], f.vy[b], f.v[b], f.P[b],
             f.gammadot[b], f.I[b], f.mu[b], 2.0 * g.x_centre(ix) / D, f.T[b], f.s_xx[b], f.s_xy[b], f.s_yx[b],
             f.s_yy[b]});
    }
  return t.str();
}

}  // namespace

std::map<std::string, std::string> build_tables(const AnalysisSet& set) {
  const TableInputs in(set);
  std::map<std::string, std::string> out;
  out["outlet_velocity.csv"] = outlet_table(in);
  out["centreline.csv"] = centreline_table(in);
  out["inertial_profiles.csv"] = inertial_profiles_table(in);
  equi_tables(in, set.params.gravity, out);
  out["field.csv"] = field_table(in);
  return out;
}

void write_tables(const std::filesystem::path& dir, const AnalysisSet& set) {
  const auto tables = build_tables(set);
  ensure_directory(dir / "tables");
  for (const auto& [name, text] : tables) write_file_atomic(dir / "tables" / name, text);
}

}  // namespace dem::analysis
