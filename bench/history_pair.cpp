// Owns: silodem_history_pair, the silodem half of bench/compare_lammps_history.sh: one contact driven along a path.
// Not here: the law (contact_model.hpp), the walls (silo_geometry.cpp), the comparison, the LAMMPS decks.
//
// A grain pair goes through a contact kernel's spring-law entry, a disk on the base through add_wall_forces; each
// step's forces and torques are printed as a CSV time series.
//
//   silodem_history_pair slide|rotate|bounce|wall [--kernel scalar|compact] [--set contact.KEY=VALUE] [--NAME VALUE]
// The kinematics are those of bench/lammps/in.history_pair (slide, rotate, bounce) and in.history_wall, NAMEs as
// their variables: r1 r2 delta v n1 period spin x0 nrun. Each step n = 0..nrun sets the disks' positions,
// velocities and spins to their values at t = n dt and evaluates the forces once with the spring advanced by dt,
// as Simulation::compute_forces does in a step (n = 0 is the initial force evaluation: dt = 0, no advance).
// Contact parameters: the config's defaults with contact.k_t = 2/7 contact.k_n, then each --set (dt: time.dt);
// --set contact.rolling=sds adds the rolling resistance (the law is the config's, contact_law()).
// bench/compare_lammps_rolling.sh drives slide (v = 0: a disk spinning on a fixed one), bounce and wall with it.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "engine/contact_history.hpp"
#include "engine/silo_geometry.hpp"
#include "kernels/contact_kernel.hpp"
#include "sim/simulation.hpp"

namespace {

using namespace dem;

// The prescribed motion: the decks' variables of the same names (bench/compare_lammps_history.sh sets them all).
struct Path {
  std::string scenario;
  std::map<std::string, double> v{{"r1", 0.5},  {"r2", 0.5},     {"delta", 1e-3}, {"v", 0.1},  {"n1", 500},
                                  {"period", 2}, {"spin", 0.0},  {"x0", 5.0},     {"nrun", 1000}};
  double operator[](const char* k) const { return v.at(k); }
};

// Forward for n <= n1 steps, then back: the signed number of steps travelled, and the direction.
double slide_steps(int64_t n, int64_t n1) { return static_cast<double>(n - 2 * (n > n1 ? n - n1 : 0)); }
double slide_sign(int64_t n, int64_t n1) { return n > n1 ? -1.0 : 1.0; }

// Sets grain 0 (and 1 for a pair) to the path at step n (LAMMPS's fix move: linear/variable, rotate).
void place(ParticleArrays& p, const Path& path, int64_t n, double dt, const double (&x_start)[2][2]) {
  const int64_t n1 = static_cast<int64_t>(path["n1"]);
  if (path.scenario == "rotate") {  // rigidly about the origin at 2 pi / period; both spin with it
    const double w = 2.0 * std::numbers::pi / path["period"];
    const double arg = w * (static_cast<double>(n) * dt);
    const double c = std::cos(arg), s = std::sin(arg);
    for (int i = 0; i < 2; ++i) {
      const double ax = x_start[i][0], ay = x_start[i][1];
      const double dx = ax * c - ay * s, dy = ay * c + ax * s;  // a cos + (z x a) sin
      p.x[i] = dx;
      p.y[i] = dy;
      p.vx[i] = -w * dy;
      p.vy[i] = w * dx;
      p.omega[i] = w;
    }
    return;
  }
  if (path.scenario == "bounce") {  // grain 1 along +x over grain 2 at rest, y - y0 = delta (1 - cos)
    const double w = 2.0 * std::numbers::pi / path["period"];
    const double arg = w * (static_cast<double>(n) * dt);
    p.x[0] = x_start[0][0] + path["v"] * dt * static_cast<double>(n);
    p.y[0] = x_start[0][1] + path["delta"] * (1.0 - std::cos(arg));
    p.vx[0] = path["v"];
    p.vy[0] = path["delta"] * w * std::sin(arg);
    p.omega[0] = path["spin"];
    return;
  }
  // slide (grain 1 over grain 2 at rest) and wall (the one disk over the base)
  p.x[0] = x_start[0][0] + path["v"] * dt * slide_steps(n, n1);
  p.y[0] = x_start[0][1];
  p.vx[0] = path["v"] * slide_sign(n, n1);
  p.vy[0] = 0.0;
  p.omega[0] = path["spin"];
}

int run(int argc, char** argv) {
  if (argc < 2)
    throw std::invalid_argument("usage: silodem_history_pair slide|rotate|bounce|wall [--kernel K] [--set KEY=VALUE] "
                                "[--NAME VALUE]");
  Path path;
  path.scenario = argv[1];
  if (path.scenario != "slide" && path.scenario != "rotate" && path.scenario != "bounce" && path.scenario != "wall")
    throw std::invalid_argument("scenario '" + path.scenario + "': expected slide, rotate, bounce or wall");
  SimConfig cfg;
  cfg.contact_k_t = 2.0 / 7.0 * cfg.contact_k_n;
  std::string kernel_name = "scalar";
  for (int a = 2; a < argc; a += 2) {
    const std::string opt = argv[a];
    if (a + 1 >= argc) throw std::invalid_argument("option " + opt + " needs a value");
    const std::string val = argv[a + 1];
    if (opt == "--kernel") {
      kernel_name = val;
    } else if (opt == "--set") {
      apply_override(cfg, val);
    } else if (opt.rfind("--", 0) == 0 && path.v.count(opt.substr(2))) {
      char* end = nullptr;
      path.v[opt.substr(2)] = std::strtod(val.c_str(), &end);
      if (end == val.c_str() || *end) throw std::invalid_argument(opt + " " + val + ": not a number");
    } else {
      throw std::invalid_argument("unknown option " + opt);
    }
  }
  if (!(cfg.contact_k_t > 0.0)) throw std::invalid_argument("contact.k_t must be > 0 (this drives the spring)");
  const ContactParams cp = make_contact_params(cfg);
  const double dt = cfg.time_dt;
  const bool wall = path.scenario == "wall";

  ParticleArrays p;
  const double L = path["r1"] + path["r2"] - path["delta"];
  double start[2][2] = {{0.0, 0.0}, {0.0, 0.0}};
  if (path.scenario == "slide" || path.scenario == "bounce") start[0][1] = L;  // grain 1 above grain 2 (at 0, 0)
  if (path.scenario == "rotate") start[0][1] = 0.5 * L, start[1][1] = -0.5 * L;
  if (wall) start[0][0] = path["x0"], start[0][1] = path["r1"] - path["delta"];
  p.add(start[0][0], start[0][1], 2.0 * path["r1"], cfg.particles_density, 1);
  if (!wall) p.add(start[1][0], start[1][1], 2.0 * path["r2"], cfg.particles_density, 2);

  // the pair: a one-entry half list (0, 1) and its shear displacement, as ContactHistory keeps it per entry
  NeighborList nl;
  nl.offsets = wall ? std::vector<uint32_t>{0, 0} : std::vector<uint32_t>{0, 1, 1};
  if (!wall) nl.neighbors.push_back(1), nl.pair_i.push_back(0);
  nl.builds = 1;
  double shear_x[1] = {0.0}, shear_y[1] = {0.0}, roll[1] = {0.0};
  const ContactLaw contact = contact_law(cp);
  const KernelInfo& kernel = select_kernel(kernel_name, contact);
  KernelScratch scratch;
  // the wall: the closed base y = 0 of a silo wide enough that the side walls are far (a spring per base half:
  // the path must stay on one side of x = 0, as x0 = 5 does)
  SiloGeometry geom{40.0, 0.0, 3.0, false};
  WallSprings springs;
  const std::vector<uint32_t> candidates{0};

  const std::string law = wall ? std::string("add_wall_forces") : "kernel " + std::string(kernel.name);
  std::printf("# silodem_history_pair %s: %s, k_n %.17g k_t %.17g e_p %.17g e_w %.17g mu_p %.17g mu_w %.17g "
              "eta_t_ratio %.17g dt %.17g rolling %s k_r %.17g gamma_r %.17g mu_r %.17g\n",
              path.scenario.c_str(), law.c_str(), cfg.contact_k_n, cfg.contact_k_t,
              cfg.contact_e_p, cfg.contact_e_w, cfg.contact_mu_p, cfg.contact_mu_w, cfg.contact_eta_t_ratio, dt,
              cfg.contact_rolling.c_str(), cfg.contact_k_r, cfg.contact_gamma_r, cfg.contact_mu_r);
  std::printf("step,t,id,x,y,vx,vy,omega,fx,fy,torque\n");
  const int64_t nrun = static_cast<int64_t>(path["nrun"]);
  for (int64_t n = 0; n <= nrun; ++n) {
    place(p, path, n, dt, start);
    for (std::size_t i = 0; i < p.size(); ++i) p.fx[i] = p.fy[i] = p.torque[i] = 0.0;
    const double step_dt = n == 0 ? 0.0 : dt;  // the initial forces advance no spring
    if (wall)
      add_wall_forces(p, candidates, geom, cp, WallState{contact, &springs, step_dt}, nullptr);
    else
      kernel.fn(contact)(p, nl, cp, PairState{shear_x, shear_y, step_dt, roll}, nullptr, 1, scratch);
    for (std::size_t i = 0; i < p.size(); ++i)
      std::printf("%lld,%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", static_cast<long long>(n),
                  static_cast<double>(n) * dt, p.id[i], p.x[i], p.y[i], p.vx[i], p.vy[i], p.omega[i], p.fx[i],
                  p.fy[i], p.torque[i]);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "silodem_history_pair: %s\n", e.what());
    return 2;
  }
}
