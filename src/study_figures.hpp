// Owns: the study's figures: the data each one draws (figN.csv), its gnuplot script, and running gnuplot.
// Not here: computing the fields or tables (analysis/), running the study (study.cpp).
#pragma once
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/errors.hpp"

namespace dem {

// gnuplot missing or failing, or a table without a column a figure needs. Exit status 1.

// Renders into study_dir/figures/: fig1 (snapshot), fig2..fig10, figS1, figS2 of the paper, plus
// fig_beverloo (discharge rate against D with a fitted 2-D Beverloo law) and fig_mu_I; each figX.png beside
// figX.csv (the data drawn) and figX.gp (the script). A figure whose tables are absent is skipped with a
// warning. Returns the PNGs written. Throws FigureError when gnuplot is not on PATH (after the CSVs).
std::vector<std::filesystem::path> render_figures(const std::filesystem::path& study_dir);

// 2-D Beverloo law W = C sqrt(g) (D - k d)^(3/2), least squares in W: for each k, C is linear (closed form);
// k minimizes the residual (golden section on [0, min D)). d = g = 1.
struct BeverlooFit {
  double C = 0.0;     // [rho d^(1/2) ... ] prefactor, rho = d = g = 1
  double k = 0.0;     // [1] the empty annulus in diameters
  double rms = 0.0;   // root mean square residual of W
};
BeverlooFit fit_beverloo(const std::vector<double>& D, const std::vector<double>& W);

}  // namespace dem
