#!/bin/bash
# Owns: the check of silodem's rolling resistance (contact.rolling = "sds") against LAMMPS pair granular's and
# fix wall/gran granular's `rolling sds`: scenarios, parameters, tolerance. Not here: the deck
# (bench/lammps/in.rolling), the driver (history_pair.cpp), the comparison (compare_lammps_history.py), the law.
#
# Usage: bench/compare_lammps_rolling.sh [path/to/silodem_history_pair]   (default build/silodem_history_pair;
#   cmake --build build --target silodem_history_pair, SILODEM_BUILD_BENCHMARKS=ON)
#   env: TOL=1e-10 (the largest allowed max|difference| / max|LAMMPS| of F_n and the torques)
# Needs: lmp (Debian lammps, GRANULAR package) and python3: apt-get install -y lammps
#
# The same prescribed path in both programs, every step's force and torque compared (step 0 included). mu = 0
# for the tangential force (zero in both: pair granular's tangential torque has the lever r - delta/2, silodem's
# r), so the torques are the rolling ones; k_r 5e5, gamma_r 400, mu_r 0.1 (silodem's defaults), k_n 1e6, e 0.9:
#   spin_stick  disk 1 (d = 1) at overlap 1e-3 on a fixed equal disk, spinning at 0.02 for 300 steps: the rolling
#               spring winds up and stays below mu_r |F_n| (it would reach it at ~390 steps)
#   spin_slip   the same at 0.2 for 200 steps: reaches the limit at ~32 steps, then slips at R_eff mu_r |F_n|
#   bounce      spinning at 0.2 and rising and falling by 2e-3 every 1000 steps (3 times): the contact opens
#               (the rolling displacement forgotten) and forms again, with normal velocity; slipping throughout
#   bounce_stick the same spinning at 1e-3: below the limit but where a new contact's |F_n| is small, so a
#               displacement kept across the opening would show (at 0.2 the cap hides it)
#   wall        a disk (d = 1) at overlap 1e-3 on the base spinning at 0.2 for 300 steps (R_eff = r)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
prog=${1:-$here/../build/silodem_history_pair}
tol=${TOL:-1e-10}
prog=$(realpath -e "$prog" 2>/dev/null || echo "$prog")  # the script changes directory
[ -x "$prog" ] || { echo "compare_lammps_rolling.sh: no silodem_history_pair at $prog (pass its path)" >&2; exit 2; }
command -v lmp >/dev/null || { echo "compare_lammps_rolling.sh: lmp not found (apt-get install -y lammps)" >&2; exit 2; }
work=$(mktemp -d /tmp/silodem_rolling_vs_lammps.XXXXXX)
cd "$work"
export OMP_NUM_THREADS=1

kn=1.0e6 kt=285714.28571428571 e=0.9 ratio=0.5 kr=5.0e5 gr=400.0 mur=0.1 dt=1.0e-4
law_silodem=(--set contact.k_n=$kn --set contact.k_t=$kt --set contact.e_p=$e --set contact.e_w=$e
  --set contact.mu_p=0 --set contact.mu_w=0 --set contact.eta_t_ratio=$ratio --set time.dt=$dt
  --set contact.rolling=sds --set contact.k_r=$kr --set contact.gamma_r=$gr --set contact.mu_r=$mur)
law_lammps=(-var kn $kn -var kt $kt -var e $e -var ratio $ratio -var kr $kr -var gr $gr -var mur $mur -var dt $dt)
# name  deck scenario  silodem scenario  path (NAME VALUE pairs: the deck's variables and the driver's options)
scenarios=(
  "spin_stick spin slide r1 0.5 r2 0.5 delta 1e-3 spin 0.02 nrun 300"
  "spin_slip spin slide r1 0.5 r2 0.5 delta 1e-3 spin 0.2 nrun 200"
  "bounce bounce bounce r1 0.5 r2 0.5 delta 1e-3 spin 0.2 period 0.1 nrun 3000"
  "bounce_stick bounce bounce r1 0.5 r2 0.5 delta 1e-3 spin 1e-3 period 0.1 nrun 3000"
  "wall wall wall r1 0.5 delta 1e-3 x0 5.0 spin 0.2 nrun 300"
)
echo "silodem: $prog; LAMMPS: $(lmp -h | sed -n 's/^Large-scale[^-]*- //p' | head -1); tolerance $tol"
status=0
for sc in "${scenarios[@]}"; do
  read -r name lscen sscen rest <<<"$sc"
  read -ra kv <<<"$rest"
  lvars=() sopts=(--v 0.0 --n1 1000000)  # the driver's slide and bounce at v = 0: the disk only spins
  for ((k = 0; k < ${#kv[@]}; k += 2)); do
    lvars+=(-var "${kv[k]}" "${kv[k + 1]}")
    sopts+=("--${kv[k]}" "${kv[k + 1]}")
  done
  lmp -in "$here/lammps/in.rolling" -log "log.$name" -screen none -var scen "$lscen" "${law_lammps[@]}" \
    "${lvars[@]}" -var out "dump.$name" >/dev/null
  "$prog" "$sscen" --kernel scalar "${law_silodem[@]}" "${sopts[@]}" >"silodem.$name.csv"
  kind=pair
  [ "$sscen" = wall ] && kind=wall
  python3 "$here/compare_lammps_history.py" "$name" "silodem.$name.csv" "dump.$name" "$kind" 0 "$tol" || status=1
done
echo "series and logs: $work"
exit $status
