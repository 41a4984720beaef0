// Owns: running silodem's Python package (python/silodem: figures, fits, report) as a child process:
// finding the interpreter and the package, and mapping the child's exit status. Not here: the figures
// themselves (python/silodem/figures/), the study (study.cpp).
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace dem {

// Where the Python side is taken from. interpreter: $SILODEM_PYTHON, else Debian's /usr/bin/python3 (the
// interpreter python3-matplotlib and friends install into), else python3 on PATH. package_dir (put first
// on the child's PYTHONPATH): $SILODEM_PYTHONPATH, else the source tree's python/ (compiled in), else the
// install location (compiled in), else empty (the interpreter's own sys.path). `why` says which was chosen.
struct PythonSetup {
  std::string interpreter;
  std::string package_dir;
  std::string why;
};
PythonSetup find_python();

// Runs `interpreter -m module args...` with the package on PYTHONPATH and MPLBACKEND=Agg; stdout and stderr
// are the caller's. Returns the child's exit status. Throws FigureError when the interpreter cannot run.
int run_python_module(const std::string& module, const std::vector<std::string>& args);

// `python3 -m silodem.figures study_dir`: every figure's PNG, PDF and CSV, and fits.json, in
// study_dir/figures. Throws ConfigError when the folder cannot be read (the child said why), FigureError
// when the figures could not be drawn (e.g. matplotlib missing: the CSVs are written).
void render_figures(const std::filesystem::path& study_dir);

// `python3 -m silodem.report study_dir [--out file]`: study_dir/report.html. Same errors.
void write_report(const std::filesystem::path& study_dir, const std::filesystem::path& out = {});

}  // namespace dem
