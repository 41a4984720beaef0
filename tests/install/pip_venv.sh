#!/usr/bin/env bash
# Owns: the pip install test: python/ installed the way Python users install it (`pip install` into a fresh
# `python3 -m venv --system-site-packages`, with no package index), then the installed console scripts draw a
# tiny study's figures and report from the venv alone, and the package's version is the binary's.
# Not here: the figures' content (tests/ensemble/test_figures.cpp, python/tests). Usage: pip_venv.sh SILODEM SOURCE_DIR
set -euo pipefail
silodem=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "pip_venv: $*" >&2; exit 1; }
export MPLCONFIGDIR="$work/mpl" PIP_CACHE_DIR="$work/pip-cache" PIP_DISABLE_PIP_VERSION_CHECK=1
unset PYTHONPATH PYTHONHOME

# The smallest study every figure draws from: 3 cases (D 5 and 6 at H 15, H 10 at D 6) of 2 members each.
cat >"$work/study.toml" <<'EOF'
[study]
runs = 2
steps = 1000
orifice_widths = [5, 6]
orifice_sweep_height = 15
heights = [10, 15]
particle_counts = [200, 300]
height_sweep_orifice = 6
snapshots_per_member = 1
[silo]
width = 20.0
[fill]
min_steps = 2000
[run]
seed = 7
transient_steps = 1000
[analysis]
sample_every = 50
EOF
"$silodem" study "$work/study.toml" --quiet --no-figures --out "$work/study" >"$work/study.log" 2>&1 ||
  { cat "$work/study.log" >&2; fail "the study failed"; }

# Installed from a copy: setuptools builds in the tree it is given (build/, silodem.egg-info/), and the copy is
# removed before drawing, so nothing can import the package from the source.
mkdir "$work/src"
cp -r "$src/python" "$work/src/python"
rm -rf "$work/src/python/tests"
/usr/bin/python3 -m venv --system-site-packages "$work/venv"
venv_python="$work/venv/bin/python"
(cd "$work/src" && "$venv_python" -m pip install --no-build-isolation --no-deps --no-index ./python) \
  >"$work/pip.log" 2>&1 || { cat "$work/pip.log" >&2; fail "pip install failed"; }
rm -rf "$work/src"
cd "$work"

# The venv's interpreter imports the installed copy (under the venv's site-packages), whose metadata declares the
# dependencies and carries the binary's version.
where=$("$venv_python" -c 'import silodem; print(silodem.__file__)')
case "$where" in "$work"/venv/lib/python3*/site-packages/silodem/__init__.py) ;; *) fail "imported $where" ;; esac
installed=$("$venv_python" -c 'import importlib.metadata as m; print(m.version("silodem"))')
binary=$("$silodem" --version | head -1 | sed -n 's/^silodem \([^ ]*\).*/\1/p')
[ -n "$binary" ] && [ "$installed" = "$binary" ] || fail "the package's version '$installed' is not the binary's '$binary'"
requires=$("$venv_python" -c 'import importlib.metadata as m; print(" ".join(sorted(m.requires("silodem"))))')
[ "$requires" = "h5py matplotlib numpy pandas scipy xarray" ] || fail "declared dependencies: $requires"

# The console scripts run the venv's interpreter, and draw.
for script in silodem-figures silodem-report; do
  [ "$(head -1 "$work/venv/bin/$script")" = "#!$venv_python" ] || fail "$script does not run the venv's python"
done
"$work/venv/bin/silodem-figures" "$work/study" >"$work/figures.log" 2>&1 ||
  { cat "$work/figures.log" >&2; fail "silodem-figures failed"; }
for fig in fig1 fig2 fig3 fig4 fig5 fig6 fig7 fig8 fig9 fig10 figS1 figS2 fig_beverloo fig_mu_I; do
  for ext in png pdf csv; do
    [ -s "$work/study/figures/$fig.$ext" ] || fail "silodem-figures drew no figures/$fig.$ext"
  done
done
[ -s "$work/study/figures/fits.json" ] || fail "no figures/fits.json"
"$work/venv/bin/silodem-report" "$work/study" --out "$work/report.html" >"$work/report.log" 2>&1 ||
  { cat "$work/report.log" >&2; fail "silodem-report failed"; }
grep -q '<html' "$work/report.html" || fail "report.html is not HTML"
# A bad folder: the script's exit status is main's (2, a data error), as `python3 -m silodem.figures` gives.
status=0
"$work/venv/bin/silodem-figures" "$work/nope" >/dev/null 2>&1 || status=$?
[ "$status" -eq 2 ] || fail "silodem-figures on a missing folder exited $status, not 2"
echo "pip install into a venv: silodem $installed from $where; figures and report drawn"
