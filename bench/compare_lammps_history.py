# Owns: the comparison of one scenario's two force series (silodem_history_pair's CSV, a LAMMPS dump).
# Not here: running either program (bench/compare_lammps_history.sh), the decks (bench/lammps/in.history_*), the law.
#
#   python3 bench/compare_lammps_history.py LABEL SILODEM.csv LAMMPS.dump pair|wall MU TOL
# Prints one line: the largest |F_t(silodem) - F_t(LAMMPS)| over the run divided by the largest |F_t(LAMMPS)|,
# the same for F_n and the torques, the largest position difference (the two paths must be the same), and what
# the run went through (steps on the Coulomb cone, steps apart: LAMMPS's force on disk 1 zero, sign changes of
# F_t). Exit 1 when a ratio exceeds TOL or the series do not cover the same steps. Pure Python (no numpy).
import math
import sys


def read_silodem(path):
    rows = {}
    with open(path) as f:
        header = None
        for line in f:
            if line.startswith("#"):
                continue
            cols = line.strip().split(",")
            if header is None:
                header = cols
                continue
            r = dict(zip(header, cols))
            rows[(int(r["step"]), int(r["id"]))] = {k: float(r[k]) for k in ("x", "y", "fx", "fy", "torque")}
    return rows


def read_lammps(path):  # dump custom: id x y vx vy omegaz fx fy tqz
    rows = {}
    with open(path) as f:
        lines = f.read().split("\n")
    k = 0
    while k < len(lines):
        if lines[k].startswith("ITEM: TIMESTEP"):
            step = int(lines[k + 1])
            natoms = int(lines[k + 3])
            cols = lines[k + 8].split()[2:]
            for a in range(natoms):
                r = dict(zip(cols, lines[k + 9 + a].split()))
                rows[(step, int(r["id"]))] = {"x": float(r["x"]), "y": float(r["y"]), "fx": float(r["fx"]),
                                              "fy": float(r["fy"]), "torque": float(r["tqz"])}
            k += 9 + natoms
        else:
            k += 1
    return rows


def normal_and_tangential(rows, step, kind):
    """F_n, F_t of the force on disk 1 (F_t along t = z x n, n from disk 2 or the wall to disk 1)."""
    a = rows[(step, 1)]
    if kind == "pair":
        b = rows[(step, 2)]
        dx, dy = a["x"] - b["x"], a["y"] - b["y"]
        dist = math.hypot(dx, dy)
        nx, ny = dx / dist, dy / dist
    else:
        nx, ny = 0.0, 1.0
    return a["fx"] * nx + a["fy"] * ny, -a["fx"] * ny + a["fy"] * nx


def main():
    label, s_path, l_path, kind, mu, tol = sys.argv[1:7]
    mu, tol = float(mu), float(tol)
    s, l = read_silodem(s_path), read_lammps(l_path)
    if set(s) != set(l) or not s:
        print("%-22s FAIL: the series cover different steps (silodem %d rows, LAMMPS %d)" % (label, len(s), len(l)))
        return 1
    steps = sorted({k[0] for k in s})
    d_ft = d_fn = d_tq = d_x = 0.0
    m_ft = m_fn = m_tq = 0.0
    on_cone = flips = apart = 0
    last_sign = 0
    for n in steps:
        fn_s, ft_s = normal_and_tangential(s, n, kind)
        fn_l, ft_l = normal_and_tangential(l, n, kind)
        d_ft, d_fn = max(d_ft, abs(ft_s - ft_l)), max(d_fn, abs(fn_s - fn_l))
        m_ft, m_fn = max(m_ft, abs(ft_l)), max(m_fn, abs(fn_l))
        if fn_l == 0.0 and ft_l == 0.0:
            apart += 1
        elif abs(ft_l) >= mu * abs(fn_l) * (1.0 - 1e-9):
            on_cone += 1
        sign = (ft_l > 0) - (ft_l < 0)
        if sign and last_sign and sign != last_sign:
            flips += 1
        last_sign = sign or last_sign
    for key in s:
        d_tq = max(d_tq, abs(s[key]["torque"] - l[key]["torque"]))
        m_tq = max(m_tq, abs(l[key]["torque"]))
        d_x = max(d_x, abs(s[key]["x"] - l[key]["x"]), abs(s[key]["y"] - l[key]["y"]))
    # relative to the largest LAMMPS value; a quantity that is zero throughout (F_t at mu = 0, the rolling check)
    # is compared absolutely
    r_ft, r_fn, r_tq = (d / m if m > 0.0 else d for d, m in ((d_ft, m_ft), (d_fn, m_fn), (d_tq, m_tq)))
    ok = max(r_ft, r_fn, r_tq) <= tol
    print("%-22s F_t %.2e  F_n %.2e  torque %.2e  (max|F_t| %.6g, max|F_n| %.6g; |dx| %.1e; of %d steps %d on the "
          "cone, %d apart; F_t changed sign %d times)  %s"
          % (label, r_ft, r_fn, r_tq, m_ft, m_fn, d_x, len(steps), on_cone, apart, flips,
             "ok" if ok else "FAIL (tol %g)" % tol))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
