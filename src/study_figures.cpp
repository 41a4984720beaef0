// Owns: gathering each figure's data from the cases' merged tables into figX.csv, generating its gnuplot
// script (pngcairo, the paper's notation) and running gnuplot. Not here: the tables (analysis/), the study.
#include "study_figures.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/config.hpp"
#include "core/child_process.hpp"
#include "core/io.hpp"

namespace dem {
namespace fs = std::filesystem;
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kMatchTol = 1e-6;  // [1] tolerance when a figure selects rows by I* or x_bar (values are decimal)
constexpr double kMapTop = 50.0;    // [d] Fig. 3 shows y up to 50, as the paper's caption says
constexpr double kCentrelineTop = 60.0;  // [d] Fig. 5's y range (the region of orifice influence and above)
constexpr double kInsetTop = 5.0;   // [d] Fig. 5's inset: the first five diameters
// The paper's I* for Figs. 7-9, and the other seven for S1 (three) and S2 (four).
const std::vector<double> kMainI = {0.0015, 0.1, 0.3};
const std::vector<double> kS1I = {0.0025, 0.005, 0.01};
const std::vector<double> kS2I = {0.05, 0.15, 0.2, 0.25};
// Fig. 6: the heights y [d] of I(x_bar); (a) next to the outlet, (b) further up (the paper does not list them).
const std::vector<double> kFig6aY = {0, 1, 2, 3, 4, 5};
const std::vector<double> kFig6bY = {6, 8, 10, 15, 20, 30};

// Notation (UTF-8 combining marks; pngcairo renders them): x̄, v̄, v̂, γ̇.
const std::string kXbar = "x\u0304";
const std::string kVbar = "v\u0304";
const std::string kVhat = "v\u0302";

// ---------- tables ----------

struct Table {
  std::vector<std::string> cols;
  std::vector<std::vector<double>> rows;
  fs::path source;
  int col(const std::string& name) const {
    for (std::size_t i = 0; i < cols.size(); ++i)
      if (cols[i] == name) return static_cast<int>(i);
    throw FigureError(source.string() + ": no column '" + name + "'");
  }
  bool has(const std::string& name) const { return std::find(cols.begin(), cols.end(), name) != cols.end(); }
};

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream s(line);
  while (std::getline(s, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

double parse_cell(const std::string& c) {
  if (c.empty()) return kNaN;
  char* end = nullptr;
  const double v = std::strtod(c.c_str(), &end);
  return end == c.c_str() ? kNaN : v;
}

std::optional<Table> read_table(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  Table t;
  t.source = path;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (t.cols.empty()) {
      t.cols = split_csv_line(line);
      for (auto& c : t.cols) c.erase(std::remove(c.begin(), c.end(), ' '), c.end());
      continue;
    }
    std::vector<double> row;
    for (const auto& c : split_csv_line(line)) row.push_back(parse_cell(c));
    row.resize(t.cols.size(), kNaN);
    t.rows.push_back(std::move(row));
  }
  if (t.cols.empty()) return std::nullopt;
  return t;
}

// Long-form CSV writer: the figure's data, one row per point, NaN for missing.
class CsvOut {
 public:
  explicit CsvOut(std::vector<std::string> cols) : cols_(std::move(cols)) {
    s_.precision(10);
    for (std::size_t i = 0; i < cols_.size(); ++i) s_ << (i ? "," : "") << cols_[i];
    s_ << '\n';
  }
  void row(const std::vector<double>& v) {
    data_.push_back(v);
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i) s_ << ',';
      if (std::isfinite(v[i]))
        s_ << v[i];
      else
        s_ << "NaN";
    }
    s_ << '\n';
    ++rows_;
  }
  // gnuplot column number (1-based) of a column.
  int at(const std::string& name) const {
    for (std::size_t i = 0; i < cols_.size(); ++i)
      if (cols_[i] == name) return static_cast<int>(i) + 1;
    throw std::logic_error("figure CSV has no column " + name);
  }
  std::size_t rows() const { return rows_; }
  const std::vector<std::vector<double>>& data() const { return data_; }
  std::string str() const { return s_.str(); }

 private:
  std::vector<std::string> cols_;
  std::vector<std::vector<double>> data_;
  std::ostringstream s_;
  std::size_t rows_ = 0;
};

// ---------- the study's cases ----------

struct Case {
  std::string name;
  double D = 0, H = 0;
  fs::path dir;  // the ensemble folder
  std::optional<Table> table(const std::string& file) const { return read_table(dir / "merged" / "tables" / file); }
};

struct Study {
  std::vector<Case> cases;
  double sweep_height = 0;   // H of the D sweep
  double sweep_orifice = 0;  // D of the H sweep
  std::vector<Case> d_sweep() const {
    std::vector<Case> out;
    for (const auto& c : cases)
      if (c.H == sweep_height) out.push_back(c);
    std::sort(out.begin(), out.end(), [](const Case& a, const Case& b) { return a.D < b.D; });
    return out;
  }
  std::vector<Case> h_sweep() const {
    std::vector<Case> out;
    for (const auto& c : cases)
      if (c.D == sweep_orifice) out.push_back(c);
    std::sort(out.begin(), out.end(), [](const Case& a, const Case& b) { return a.H < b.H; });
    return out;
  }
  std::optional<Case> base() const {
    for (const auto& c : cases)
      if (c.D == sweep_orifice && c.H == sweep_height) return c;
    return std::nullopt;
  }
};

Study load_study_dir(const fs::path& dir) {
  Study st;
  const fs::path manifest = dir / "study.json";
  if (fs::exists(manifest)) {
    const auto j = nlohmann::json::parse(read_file(manifest));
    st.sweep_height = j.at("orifice_sweep_height").get<double>();
    st.sweep_orifice = j.at("height_sweep_orifice").get<double>();
    for (const auto& c : j.at("cases"))
      st.cases.push_back({c.at("name").get<std::string>(), c.at("D").get<double>(), c.at("H").get<double>(),
                          dir / c.at("name").get<std::string>()});
  } else {
    // No manifest: every D<d>-H<h> folder is a case; the D sweep is at the most common H, the H sweep at max D.
    const std::regex re(R"(D([0-9.]+)-H([0-9.]+))");
    std::map<double, int> per_h;
    for (const auto& e : fs::directory_iterator(dir)) {
      std::smatch m;
      const std::string n = e.path().filename().string();
      if (e.is_directory() && std::regex_match(n, m, re)) {
        st.cases.push_back({n, std::stod(m[1]), std::stod(m[2]), e.path()});
        ++per_h[std::stod(m[2])];
        st.sweep_orifice = std::max(st.sweep_orifice, std::stod(m[1]));
      }
    }
    int best = 0;
    for (const auto& [h, n] : per_h)
      if (n > best) best = n, st.sweep_height = h;
  }
  // Only cases that have been merged take part.
  std::vector<Case> kept;
  for (const auto& c : st.cases)
    if (fs::exists(c.dir / "merged")) kept.push_back(c);
  st.cases = kept;
  if (st.cases.empty())
    throw FigureError(dir.string() + ": no merged cases (expected D<d>-H<h>/merged/ folders from `silodem study`)");
  return st;
}

// ---------- gnuplot scripts ----------

std::string num(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

// Rows a series draws: the same selection as a gnuplot condition (in the script) and as a C++ predicate
// (to drop series without a finite point: gnuplot stops on a plot whose points are all undefined).
struct Select {
  std::string cond;
  std::function<bool(const std::vector<double>&)> pred;
};
Select first_is(double v) {
  return {"($1==" + num(v) + ")", [v](const std::vector<double>& r) { return r[0] == v; }};
}
Select first_near(double v) {
  return {"(abs($1-" + num(v) + ")<1e-6)", [v](const std::vector<double>& r) { return std::fabs(r[0] - v) < kMatchTol; }};
}
Select first_is_second_near(double a, double b) {
  return {"($1==" + num(a) + " && abs($2-" + num(b) + ")<1e-6)",
          [a, b](const std::vector<double>& r) { return r[0] == a && std::fabs(r[1] - b) < kMatchTol; }};
}

struct Series {
  std::string title;
  Select sel;
  int x = 0, y = 0, err = 0;  // CSV columns (1-based); err = 0: no error bars
  std::string style;          // empty: linespoints
};

struct Panel {
  std::string title, xlabel, ylabel;
  bool logx = false, logy = false;
  std::string xrange, yrange, key = "top right";
  std::vector<Series> series;
  std::string extra;  // raw gnuplot lines before plot (maps, arrows)
  std::string raw_plot;  // a complete plot command instead of series
  double ox = 0, oy = 0, sx = 1, sy = 1;  // origin and size in screen fractions
};

bool drawable(const Series& se, const CsvOut* data, bool logx, bool logy) {
  if (!data) return true;
  for (const auto& r : data->data()) {
    if (!se.sel.pred(r)) continue;
    const double x = r[se.x - 1], y = r[se.y - 1];
    if (std::isfinite(x) && std::isfinite(y) && (!logx || x > 0) && (!logy || y > 0)) return true;
  }
  return false;
}

std::string plot_command(const std::string& csv, const Panel& p, const CsvOut* data) {
  if (!p.raw_plot.empty()) return p.raw_plot + "\n";
  std::vector<const Series*> kept;
  for (const auto& se : p.series)
    if (drawable(se, data, p.logx, p.logy)) kept.push_back(&se);
  // Nothing finite to draw (e.g. an I* the flow never reaches): an empty frame that says so.
  if (kept.empty())
    return "set label 99 'no data' at graph 0.5, graph 0.5 center\nunset logscale\nplot [0:1][0:1] -1 notitle\n";
  std::ostringstream s;
  s << "plot ";
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const Series& se = *kept[i];
    const std::string& cond = se.sel.cond;
    s << (i ? ", \\\n     " : "") << "'" << csv << "' skip 1 using " << se.x << ":(" << cond << " ? $" << se.y
      << " : NaN)";
    // A missing standard error (one member) draws the point without a bar rather than dropping it.
    if (se.err) s << ":(" << cond << " ? ($" << se.err << "==$" << se.err << " ? $" << se.err << " : 0) : NaN)";
    const std::string style = !se.style.empty() ? se.style
                              : se.err          ? "yerrorlines pt 7 ps 0.7 lw 1.5"
                                                : "linespoints pt 7 ps 0.7 lw 1.5";
    const int colour = static_cast<int>(&se - p.series.data()) + 1;  // stable per series across panels
    s << " with " << style << " lc " << colour << " title \"" << se.title << "\"";
  }
  s << "\n";
  return s.str();
}

std::string script(const std::string& name, int width, int height, const std::vector<Panel>& panels,
                   const CsvOut* data) {
  std::ostringstream s;
  s << "# " << name << ".gp: generated by `silodem figures`; data in " << name << ".csv\n"
    << "set encoding utf8\n"
    << "set terminal pngcairo size " << width << "," << height << " enhanced font 'DejaVu Sans,11'\n"
    << "set output '" << name << ".png'\n"
    << "set datafile separator ','\n"
    << "set datafile missing 'NaN'\n"
    << "set grid lc rgb '#dddddd'\n"
    << "set multiplot\n";
  for (const Panel& p : panels) {
    s << "reset session\nset datafile separator ','\nset datafile missing 'NaN'\nset encoding utf8\n"
      << "set grid lc rgb '#dddddd'\n"
      << "set origin " << p.ox << "," << p.oy << "\nset size " << p.sx << "," << p.sy << "\n"
      << "set title \"" << p.title << "\"\n"
      << "set xlabel \"" << p.xlabel << "\"\nset ylabel \"" << p.ylabel << "\"\n"
      << "set key " << p.key << " samplen 2 spacing 1.1 font ',9'\n";
    if (p.logx) s << "set logscale x\nset format x '10^{%L}'\n";
    if (p.logy) s << "set logscale y\nset format y '10^{%L}'\n";
    if (!p.xrange.empty()) s << "set xrange " << p.xrange << "\n";
    if (!p.yrange.empty()) s << "set yrange " << p.yrange << "\n";
    s << p.extra << plot_command(name + ".csv", p, data);
  }
  s << "unset multiplot\n";
  return s.str();
}

// Grid of panels: row-major, (r, c) with row 0 on top.
void place(Panel& p, int r, int c, int rows, int cols) {
  p.sx = 1.0 / cols;
  p.sy = 1.0 / rows;
  p.ox = c * p.sx;
  p.oy = 1.0 - (r + 1) * p.sy;
}

std::string panel_letter(int i) { return "(" + std::string(1, static_cast<char>('a' + i)) + ")"; }

std::string istar_label(double v) { return "{/:Italic I} = " + num(v); }

// ---------- running gnuplot ----------

std::optional<fs::path> find_gnuplot() {
  if (const char* env = std::getenv("SILODEM_GNUPLOT")) return fs::path(env);
  const char* path = std::getenv("PATH");
  std::istringstream s(path ? path : "");
  std::string dir;
  while (std::getline(s, dir, ':')) {
    const fs::path p = fs::path(dir.empty() ? "." : dir) / "gnuplot";
    if (::access(p.c_str(), X_OK) == 0) return p;
  }
  return std::nullopt;
}

void run_gnuplot(const fs::path& gnuplot, const fs::path& fig_dir, const std::string& name) {
  const std::string log = name + ".log";
  ChildSpec spec;
  spec.exe = gnuplot;
  spec.args = {name + ".gp"};
  spec.cwd = fig_dir;
  spec.log = log;
  const pid_t pid = spawn_child(spec);
  if (pid < 0) throw FigureError("cannot fork gnuplot");
  const int status = wait_child(pid);
  const fs::path png = fig_dir / (name + ".png");
  if (status != 0 || !fs::exists(png) || fs::file_size(png) == 0) {
    std::string tail;
    try {
      tail = read_file(fig_dir / log);
    } catch (const std::exception&) {
    }
    throw FigureError("gnuplot failed on " + (fig_dir / (name + ".gp")).string() + ":\n" + tail);
  }
  fs::remove(fig_dir / log);
}

// One figure to write: its CSV and script.
struct FigureOut {
  std::string name;
  std::string csv;
  std::string gp;
};

// ---------- the figures ----------

std::string dlabel(double D) { return "{/:Italic D} = " + num(D); }
std::string hlabel(double H) { return "{/:Italic H} = " + num(H); }

// Fig. 2: v_o(x_bar) for each H at the H sweep's D.
std::optional<FigureOut> fig2(const Study& st) {
  CsvOut csv({"H", "x_bar", "v_o", "v_o_se"});
  Panel p;
  p.title = "{/:Italic D} = " + num(st.sweep_orifice);
  p.xlabel = kXbar;
  p.ylabel = "{/:Italic v}_o";
  p.xrange = "[-1.1:1.1]";
  p.key = "bottom center";
  for (const auto& c : st.h_sweep()) {
    auto t = c.table("outlet_velocity.csv");
    if (!t) continue;
    for (const auto& r : t->rows) csv.row({c.H, r[t->col("x_bar")], r[t->col("v_o")], r[t->col("v_o_se")]});
    p.series.push_back({hlabel(c.H), first_is(c.H), 2, 3, 0, ""});
  }
  if (p.series.empty()) return std::nullopt;
  return FigureOut{"fig2", csv.str(), script("fig2", 700, 520, {p}, &csv)};
}

// Fig. 3: (a) |v| map with flow-direction arrows (streamline directions), (b) I map, base case, y <= 50.
std::optional<FigureOut> fig3(const Study& st) {
  const auto base = st.base();
  if (!base) return std::nullopt;
  auto t = base->table("field.csv");
  if (!t) return std::nullopt;
  CsvOut csv({"x", "y", "v", "vx", "vy", "I", "arrow"});
  const int cx = t->col("x"), cy = t->col("y"), cv = t->col("v"), cvx = t->col("vx"), cvy = t->col("vy"),
            ci = t->col("I");
  double xmin = 1e300, xmax = -1e300;
  for (const auto& r : t->rows) {
    if (r[cy] > kMapTop || r[cy] < -1.0) continue;
    // Arrows on every other bin (a 2 d lattice) keep the direction field readable.
    const bool arrow = std::fmod(std::fabs(std::round(r[cx])), 2.0) == 0 && std::fmod(std::fabs(std::round(r[cy])), 2.0) == 0 &&
                       std::isfinite(r[cv]) && r[cv] > 0;
    csv.row({r[cx], r[cy], r[cv], r[cvx], r[cvy], r[ci], arrow ? 1.0 : 0.0});
    xmin = std::min(xmin, r[cx]);
    xmax = std::max(xmax, r[cx]);
  }
  if (csv.rows() == 0) return std::nullopt;
  int finite_v = 0, positive_i = 0;
  for (const auto& r : csv.data()) finite_v += std::isfinite(r[2]), positive_i += r[5] > 0;
  const std::string range = "[" + num(xmin - 0.5) + ":" + num(xmax + 0.5) + "]";
  Panel a, b;
  place(a, 0, 0, 1, 2);
  place(b, 0, 1, 1, 2);
  for (Panel* p : {&a, &b}) {
    p->xlabel = "{/:Italic x}";
    p->ylabel = "{/:Italic y}";
    p->xrange = range;
    p->yrange = "[-0.5:" + num(kMapTop) + "]";
    p->extra = "set size ratio -1\nunset grid\nset palette rgbformulae 22,13,-31\n";
  }
  a.title = "(a) |{/:Bold v}| and flow direction, " + base->name;
  a.extra += "set cblabel '{/:Italic v}'\n";
  a.raw_plot =
      "plot 'fig3.csv' skip 1 using 1:2:(0.5):(0.5):3 with boxxyerror fs solid 1.0 noborder fc palette notitle, \\\n"
      "     'fig3.csv' skip 1 using 1:2:($7==1 ? 0.9*$4/$3 : NaN):(0.9*$5/$3) with vectors head size 0.3,20 "
      "lc rgb 'black' lw 0.8 notitle";
  b.title = "(b) inertial number {/:Italic I}";
  b.extra += "set logscale cb\nset cbrange [1e-4:1]\nset format cb '10^{%L}'\nset cblabel '{/:Italic I}'\n"
             "set label 1 'rapid: I > 0.1, dense: 10^{-3} < I ≤ 0.1, quasi-static: I ≤ 10^{-3}' at graph 0.02, graph 1.04 font ',8'\n";
  b.title = "(b) inertial number {/:Italic I}\\n";
  b.raw_plot = "plot 'fig3.csv' skip 1 using 1:2:(0.5):(0.5):($6 > 0 ? $6 : NaN) with boxxyerror fs solid 1.0 "
               "noborder fc palette notitle";
  const std::string empty = "set label 99 'no data' at graph 0.5, graph 0.5 center\nplot -1e9 notitle";
  if (finite_v == 0) a.raw_plot = empty;
  if (positive_i == 0) b.raw_plot = empty;
  return FigureOut{"fig3", csv.str(), script("fig3", 1200, 700, {a, b}, nullptr)};
}

// Fig. 4: (a) v_o and (b) v_bar_o against x_bar for each D.
std::optional<FigureOut> fig4(const Study& st) {
  CsvOut csv({"D", "x_bar", "v_o", "v_o_se", "v_bar_o", "v_bar_o_se"});
  Panel a, b;
  place(a, 0, 0, 1, 2);
  place(b, 0, 1, 1, 2);
  a.title = "(a)";
  b.title = "(b)";
  a.xlabel = b.xlabel = kXbar;
  a.ylabel = "{/:Italic v}_o";
  b.ylabel = kVbar + "_o";
  a.xrange = b.xrange = "[-1.1:1.1]";
  a.key = "off";
  b.key = "bottom center";
  for (const auto& c : st.d_sweep()) {
    auto t = c.table("outlet_velocity.csv");
    if (!t) continue;
    for (const auto& r : t->rows)
      csv.row({c.D, r[t->col("x_bar")], r[t->col("v_o")], r[t->col("v_o_se")], r[t->col("v_bar_o")],
               r[t->col("v_bar_o_se")]});
    const Select cond = first_is(c.D);
    a.series.push_back({dlabel(c.D), cond, 2, 3, 0, ""});
    b.series.push_back({dlabel(c.D), cond, 2, 5, 0, ""});
  }
  if (a.series.empty()) return std::nullopt;
  return FigureOut{"fig4", csv.str(), script("fig4", 1200, 500, {a, b}, &csv)};
}

// Fig. 5: v_bar(y) at x_bar = 0 for each D, with the first five diameters as an inset.
std::optional<FigureOut> fig5(const Study& st) {
  CsvOut csv({"D", "y", "v_bar", "v", "v_se"});
  Panel main, inset;
  main.xlabel = "{/:Italic y}";
  main.ylabel = kVbar + " at " + kXbar + " = 0";
  main.xrange = "[0:" + num(kCentrelineTop) + "]";
  main.key = "top right";
  inset.xrange = "[0:" + num(kInsetTop) + "]";
  inset.key = "off";
  inset.ox = 0.38;
  inset.oy = 0.35;
  inset.sx = 0.45;
  inset.sy = 0.45;
  inset.extra = "set tics font ',8'\nunset grid\nset object 1 rect from graph 0,0 to graph 1,1 behind fc rgb 'white' fs solid\n";
  for (const auto& c : st.d_sweep()) {
    auto t = c.table("centreline.csv");
    if (!t) continue;
    for (const auto& r : t->rows) {
      if (r[t->col("y")] < 0) continue;
      csv.row({c.D, r[t->col("y")], r[t->col("v_bar")], r[t->col("v")], r[t->col("v_se")]});
    }
    const Select cond = first_is(c.D);
    main.series.push_back({dlabel(c.D), cond, 2, 3, 0, ""});
    inset.series.push_back({"", cond, 2, 3, 0, ""});
  }
  if (main.series.empty()) return std::nullopt;
  return FigureOut{"fig5", csv.str(), script("fig5", 800, 600, {main, inset}, &csv)};
}

// Fig. 6: I(x_bar) in the central domain at several heights, base case; (a) near the outlet, (b) above.
std::optional<FigureOut> fig6(const Study& st) {
  const auto base = st.base();
  if (!base) return std::nullopt;
  auto t = base->table("field.csv");
  if (!t) return std::nullopt;
  CsvOut csv({"y", "x_bar", "I"});
  const int cx = t->col("x"), cy = t->col("y"), ci = t->col("I");
  Panel a, b;
  place(a, 0, 0, 1, 2);
  place(b, 0, 1, 1, 2);
  a.title = "(a) " + base->name;
  b.title = "(b)";
  for (Panel* p : {&a, &b}) {
    p->xlabel = kXbar;
    p->ylabel = "{/:Italic I}";
    p->logy = true;
    p->xrange = "[-1.1:1.1]";
    p->key = "outside right";
  }
  auto add = [&](Panel& p, const std::vector<double>& ys) {
    for (double y : ys) {
      bool any = false;
      for (const auto& r : t->rows) {
        const double xb = 2.0 * r[cx] / base->D;
        if (std::fabs(r[cy] - y) < kMatchTol && std::fabs(xb) <= 1.0 + kMatchTol && r[ci] > 0) {
          csv.row({y, xb, r[ci]});
          any = true;
        }
      }
      if (any) p.series.push_back({"{/:Italic y} = " + num(y), first_near(y), 2, 3, 0, ""});
    }
  };
  add(a, kFig6aY);
  add(b, kFig6bY);
  if (a.series.empty() && b.series.empty()) return std::nullopt;
  return FigureOut{"fig6", csv.str(), script("fig6", 1200, 500, {a, b}, &csv)};
}

// The equi-inertial long table of all D-sweep cases: D, I_star, x_bar, and every quantity.
const std::vector<std::string> kEquiCols = {"h_e", "h_e_se", "v_e", "v_e_se", "v_hat_e", "v_bar_e",
                                            "v_r", "v_hat_r", "v_bar_r"};

CsvOut equi_csv(const Study& st, std::vector<double>& ds) {
  std::vector<std::string> cols = {"D", "I_star", "x_bar"};
  cols.insert(cols.end(), kEquiCols.begin(), kEquiCols.end());
  CsvOut csv(cols);
  for (const auto& c : st.d_sweep()) {
    auto t = c.table("equi_inertial.csv");
    if (!t) continue;
    ds.push_back(c.D);
    for (const auto& r : t->rows) {
      std::vector<double> row = {c.D, r[t->col("I_star")], r[t->col("x_bar")]};
      for (const auto& name : kEquiCols) row.push_back(t->has(name) ? r[t->col(name)] : kNaN);
      csv.row(row);
    }
  }
  return csv;
}

// Panels of one equi-inertial quantity against x_bar, one per I*, one series per D.
std::vector<Panel> equi_panels(const CsvOut& csv, const std::vector<double>& ds, const std::vector<double>& istars,
                               const std::string& column, const std::string& err_column, const std::string& ylabel,
                               int row, int rows, int first_letter, bool key_on_last) {
  std::vector<Panel> out;
  for (std::size_t i = 0; i < istars.size(); ++i) {
    Panel p;
    place(p, row, static_cast<int>(i), rows, static_cast<int>(istars.size()));
    p.title = panel_letter(first_letter + static_cast<int>(i)) + " " + istar_label(istars[i]);
    p.xlabel = kXbar;
    p.ylabel = ylabel;
    p.xrange = "[-1.1:1.1]";
    p.key = key_on_last && i + 1 == istars.size() ? "outside right" : "off";
    for (double D : ds) {
      Series s{dlabel(D), first_is_second_near(D, istars[i]), csv.at("x_bar"), csv.at(column),
               err_column.empty() ? 0 : csv.at(err_column), ""};
      p.series.push_back(s);
    }
    out.push_back(p);
  }
  return out;
}

std::optional<FigureOut> equi_figure(const Study& st, const std::string& name, const std::vector<double>& istars,
                                     const std::string& top, const std::string& top_err, const std::string& top_label,
                                     const std::string& bottom, const std::string& bottom_label, int width) {
  std::vector<double> ds;
  const CsvOut csv = equi_csv(st, ds);
  if (ds.empty()) return std::nullopt;
  auto panels = equi_panels(csv, ds, istars, top, top_err, top_label, 0, 2, 0, true);
  auto lower = equi_panels(csv, ds, istars, bottom, "", bottom_label, 1, 2, static_cast<int>(istars.size()), false);
  panels.insert(panels.end(), lower.begin(), lower.end());
  return FigureOut{name, csv.str(), script(name, width, 800, panels, &csv)};
}

// Fig. 9: v_hat_r(x_bar) for the three I*, with v_bar_r as insets.
std::optional<FigureOut> fig9(const Study& st) {
  std::vector<double> ds;
  const CsvOut csv = equi_csv(st, ds);
  if (ds.empty()) return std::nullopt;
  auto main = equi_panels(csv, ds, kMainI, "v_hat_r", "", kVhat + "_r", 0, 1, 0, true);
  std::vector<Panel> panels;
  for (std::size_t i = 0; i < main.size(); ++i) {
    panels.push_back(main[i]);
    Panel inset = main[i];
    inset.title = "";
    inset.key = "off";
    inset.xlabel = "";
    inset.ylabel = kVbar + "_r";
    for (auto& s : inset.series) s.y = csv.at("v_bar_r");
    inset.sx = main[i].sx * 0.42;
    inset.sy = main[i].sy * 0.38;
    inset.ox = main[i].ox + main[i].sx * 0.5;
    inset.oy = main[i].oy + main[i].sy * 0.18;
    inset.extra = "set tics font ',7'\nset ylabel font ',8'\nunset grid\n"
                  "set object 1 rect from graph 0,0 to graph 1,1 behind fc rgb 'white' fs solid\n";
    panels.push_back(inset);
  }
  return FigureOut{"fig9", csv.str(), script("fig9", 1500, 520, panels, &csv)};
}

// Fig. 10: v_hat_r at x_bar = 0 against I* for each D.
std::optional<FigureOut> fig10(const Study& st) {
  CsvOut csv({"D", "I_star", "v_hat_r", "v_bar_r"});
  Panel p;
  p.xlabel = "{/:Italic I}";
  p.ylabel = kVhat + "_r at " + kXbar + " = 0";
  p.logx = true;
  p.key = "top left";
  for (const auto& c : st.d_sweep()) {
    auto t = c.table("equi_inertial.csv");
    if (!t) continue;
    for (const auto& r : t->rows)
      if (std::fabs(r[t->col("x_bar")]) < kMatchTol)
        csv.row({c.D, r[t->col("I_star")], r[t->col("v_hat_r")], r[t->col("v_bar_r")]});
    p.series.push_back({dlabel(c.D), first_is(c.D), 2, 3, 0, ""});
  }
  if (p.series.empty()) return std::nullopt;
  return FigureOut{"fig10", csv.str(), script("fig10", 700, 520, {p}, &csv)};
}

// Beyond the paper: mass discharge rate W(D) over the D sweep, mean and standard error over members, with
// the fitted 2-D Beverloo law.
std::optional<FigureOut> fig_beverloo(const Study& st) {
  std::vector<double> Ds, Ws, SEs;
  for (const auto& c : st.d_sweep()) {
    std::vector<double> w;
    for (const auto& e : fs::directory_iterator(c.dir)) {
      const fs::path s = e.path() / "summary.json";
      if (e.is_directory() && e.path().filename().string().rfind("member-", 0) == 0 &&
          e.path().extension() != ".tmp" && fs::exists(s)) {
        const auto j = nlohmann::json::parse(read_file(s));
        w.push_back(j.value("discharge_mass_rate", kNaN));
      }
    }
    if (w.empty()) continue;
    double mean = 0, var = 0;
    for (double v : w) mean += v / w.size();
    for (double v : w) var += (v - mean) * (v - mean);
    const double se = w.size() > 1 ? std::sqrt(var / (w.size() - 1) / w.size()) : kNaN;
    Ds.push_back(c.D);
    Ws.push_back(mean);
    SEs.push_back(se);
  }
  if (Ds.empty()) return std::nullopt;
  CsvOut csv({"D", "W", "W_se", "W_fit"});
  const bool can_fit = Ds.size() >= 2;
  const BeverlooFit fit = can_fit ? fit_beverloo(Ds, Ws) : BeverlooFit{};
  for (std::size_t i = 0; i < Ds.size(); ++i)
    csv.row({Ds[i], Ws[i], SEs[i], can_fit ? fit.C * std::pow(std::max(0.0, Ds[i] - fit.k), 1.5) : kNaN});
  Panel p;
  p.xlabel = "{/:Italic D}";
  p.ylabel = "{/:Italic W}  (mass per unit time, {/:Italic ρ} = {/:Italic g} = {/:Italic d} = 1)";
  p.key = "top left";
  p.title = "discharge rate at {/:Italic H} = " + num(st.sweep_height);
  std::ostringstream plot;
  plot << "plot 'fig_beverloo.csv' skip 1 using 1:2:3 with yerrorbars pt 7 ps 1 lc 1 title 'simulation (mean ± s.e.)'";
  if (can_fit) {
    char fit_title[200];
    std::snprintf(fit_title, sizeof fit_title, "{/:Italic W} = %.3f √{/:Italic g} ({/:Italic D} %s %.2f {/:Italic d})^{3/2}",
                  fit.C, fit.k < 0 ? "+" : "−", std::fabs(fit.k));
    plot << ", \\\n     " << num(fit.C) << "*(x-(" << num(fit.k) << "))**1.5 with lines lw 2 lc 2 title '"
         << fit_title << "'";
    p.xrange = "[" + num(std::max(0.0, Ds.front() - 1.0)) + ":" + num(Ds.back() + 1.0) + "]";
  }
  p.raw_plot = plot.str();
  p.extra = "set samples 200\n";
  return FigureOut{"fig_beverloo", csv.str(), script("fig_beverloo", 700, 520, {p}, nullptr)};
}

// Beyond the paper: the stress ratio mu against I from every trusted bin of the D-sweep cases.
std::optional<FigureOut> fig_mu_i(const Study& st) {
  CsvOut csv({"D", "I", "mu"});
  Panel p;
  p.xlabel = "{/:Italic I}";
  p.ylabel = "{/:Italic μ} = {/:Italic τ}/{/:Italic P}";
  p.logx = true;
  p.xrange = "[1e-4:2]";
  p.yrange = "[0:*]";
  p.key = "top left";
  for (const auto& c : st.d_sweep()) {
    auto t = c.table("field.csv");
    if (!t || !t->has("mu")) continue;
    const int ci = t->col("I"), cm = t->col("mu"), cy = t->col("y");
    for (const auto& r : t->rows)
      if (r[ci] > 0 && std::isfinite(r[cm]) && r[cy] >= 0) csv.row({c.D, r[ci], r[cm]});
    p.series.push_back({dlabel(c.D), first_is(c.D), 2, 3, 0, "points pt 7 ps 0.35"});
  }
  if (csv.rows() == 0) return std::nullopt;
  return FigureOut{"fig_mu_I", csv.str(), script("fig_mu_I", 700, 520, {p}, &csv)};
}

// Fig. 1: a snapshot of the base case's first member, disks to scale, reinserted grains green.
std::optional<FigureOut> fig1(const Study& st) {
  std::optional<Case> c = st.base();
  if (!c && !st.cases.empty()) c = st.cases.front();
  if (!c) return std::nullopt;
  const fs::path member = c->dir / "member-000";
  auto t = read_table(member / "snapshot.csv");
  if (!t) return std::nullopt;
  double W = 40, D = c->D;
  try {
    const SimConfig cfg = load_config((member / "config.toml").string());
    W = cfg.silo_width;
    D = cfg.silo_orifice_width;
  } catch (const std::exception&) {
  }
  CsvOut csv({"x", "y", "r", "reinserted"});
  double ytop = 0;
  for (const auto& r : t->rows) {
    csv.row({r[t->col("x")], r[t->col("y")], r[t->col("r")], r[t->col("reinserted")]});
    ytop = std::max(ytop, r[t->col("y")] + r[t->col("r")]);
  }
  Panel p;
  p.title = "snapshot, " + c->name;
  p.xlabel = "{/:Italic x}";
  p.ylabel = "{/:Italic y}";
  p.key = "off";
  p.xrange = "[" + num(-W / 2 - 2) + ":" + num(W / 2 + 2) + "]";
  p.yrange = "[-6:" + num(ytop + 2) + "]";
  std::ostringstream ex;
  ex << "set size ratio -1\nunset grid\n"
     << "set arrow 1 from " << -W / 2 << ",0 to " << -D / 2 << ",0 nohead lw 2 lc rgb 'black'\n"
     << "set arrow 2 from " << D / 2 << ",0 to " << W / 2 << ",0 nohead lw 2 lc rgb 'black'\n"
     << "set arrow 3 from " << -W / 2 << ",0 to " << -W / 2 << "," << ytop + 2 << " nohead lw 2 lc rgb 'black'\n"
     << "set arrow 4 from " << W / 2 << ",0 to " << W / 2 << "," << ytop + 2 << " nohead lw 2 lc rgb 'black'\n"
     << "set arrow 5 from " << W / 2 - 4 << "," << ytop * 0.8 << " to " << W / 2 - 4 << "," << ytop * 0.8 - 8
     << " lw 2 lc rgb 'red'\nset label 5 '{/:Italic g}' at " << W / 2 - 3 << "," << ytop * 0.8 - 4 << " tc rgb 'red'\n";
  p.extra = ex.str();
  p.raw_plot =
      "plot 'fig1.csv' skip 1 using 1:2:3:($4 > 0.5 ? 0x2ca02c : 0xc8a060) with circles fs solid 1.0 border lc "
      "rgb '#555555' lw 0.3 fc rgb variable notitle";
  const double aspect = (ytop + 8) / (W + 4);
  const int height = static_cast<int>(std::clamp(500.0 * aspect, 400.0, 2400.0));
  return FigureOut{"fig1", csv.str(), script("fig1", 600, height, {p}, nullptr)};
}

}  // namespace

BeverlooFit fit_beverloo(const std::vector<double>& D, const std::vector<double>& W) {
  if (D.size() != W.size() || D.size() < 2) throw std::invalid_argument("fit_beverloo: need at least two points");
  // For fixed k the least-squares C is sum(W f)/sum(f^2) with f = (D - k)^(3/2).
  auto residual = [&](double k, double* c_out) {
    double wf = 0, ff = 0;
    for (std::size_t i = 0; i < D.size(); ++i) {
      const double f = std::pow(std::max(0.0, D[i] - k), 1.5);
      wf += W[i] * f;
      ff += f * f;
    }
    const double C = ff > 0 ? wf / ff : 0.0;
    double r = 0;
    for (std::size_t i = 0; i < D.size(); ++i) {
      const double e = W[i] - C * std::pow(std::max(0.0, D[i] - k), 1.5);
      r += e * e;
    }
    if (c_out) *c_out = C;
    return r;
  };
  const double dmin = *std::min_element(D.begin(), D.end());
  // Coarse scan then golden section: the residual is smooth but need not be unimodal. k is not forced to be
  // positive: short runs can favour k < 0, and a fit pinned at a bound would hide that.
  constexpr int kScan = 800;  // [1] scan points over (-min D, min D); step min D / 400, finer than matters
  const double step = 2.0 * dmin / kScan;
  double best_k = -dmin + step, best_r = residual(best_k, nullptr);
  for (int i = 1; i < kScan; ++i) {
    const double k = -dmin + step * i;
    const double r = residual(k, nullptr);
    if (r < best_r) best_r = r, best_k = k;
  }
  double lo = best_k - step, hi = std::min(dmin * (1 - 1e-9), best_k + step);
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int it = 0; it < 100; ++it) {
    const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    if (residual(a, nullptr) < residual(b, nullptr))
      hi = b;
    else
      lo = a;
  }
  BeverlooFit fit;
  fit.k = 0.5 * (lo + hi);
  const double r = residual(fit.k, &fit.C);
  fit.rms = std::sqrt(r / D.size());
  return fit;
}

std::vector<fs::path> render_figures(const fs::path& study_dir) {
  const Study st = load_study_dir(study_dir);
  const fs::path fig_dir = study_dir / "figures";
  ensure_directory(fig_dir);
  using Maker = std::function<std::optional<FigureOut>(const Study&)>;
  const std::vector<std::pair<std::string, Maker>> makers = {
      {"fig1", fig1},
      {"fig2", fig2},
      {"fig3", fig3},
      {"fig4", fig4},
      {"fig5", fig5},
      {"fig6", fig6},
      {"fig7",
       [](const Study& s) {
         return equi_figure(s, "fig7", kMainI, "h_e", "h_e_se", "{/:Italic h}_e", "v_e", "{/:Italic v}_e", 1500);
       }},
      {"fig8",
       [](const Study& s) {
         return equi_figure(s, "fig8", kMainI, "v_hat_e", "", kVhat + "_e", "v_bar_e", kVbar + "_e", 1500);
       }},
      {"fig9", fig9},
      {"fig10", fig10},
      {"figS1",
       [](const Study& s) {
         return equi_figure(s, "figS1", kS1I, "v_hat_r", "", kVhat + "_r", "v_bar_r", kVbar + "_r", 1500);
       }},
      {"figS2",
       [](const Study& s) {
         return equi_figure(s, "figS2", kS2I, "v_hat_r", "", kVhat + "_r", "v_bar_r", kVbar + "_r", 1900);
       }},
      {"fig_beverloo", fig_beverloo},
      {"fig_mu_I", fig_mu_i},
  };
  std::vector<FigureOut> todo;
  for (const auto& [name, make] : makers) {
    auto f = make(st);
    if (!f) {
      std::fprintf(stderr, "figures: %s skipped (its tables are missing in %s)\n", name.c_str(),
                   study_dir.string().c_str());
      continue;
    }
    write_file_atomic(fig_dir / (f->name + ".csv"), f->csv);
    write_file_atomic(fig_dir / (f->name + ".gp"), f->gp);
    todo.push_back(std::move(*f));
  }
  const auto gnuplot = find_gnuplot();
  if (!gnuplot)
    throw FigureError("gnuplot not found on PATH (install Debian's gnuplot-nox, or set SILODEM_GNUPLOT); the "
                      "figures' CSVs and scripts are in " + fig_dir.string());
  std::vector<fs::path> made;
  for (const auto& f : todo) {
    run_gnuplot(*gnuplot, fig_dir, f.name);
    made.push_back(fig_dir / (f.name + ".png"));
  }
  return made;
}

}  // namespace dem
