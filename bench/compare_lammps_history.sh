#!/bin/bash
# Owns: the check of silodem's tangential spring against LAMMPS gran/hooke/history: scenarios, parameters, tolerance.
# Not here: the decks (bench/lammps/in.history_*), the driver (history_pair.cpp), the comparison (*.py), the law.
#
# compare_lammps_history.sh -- silodem's contact.k_t > 0 law and LAMMPS's, contact by contact, step by step.
#
# Usage: bench/compare_lammps_history.sh [path/to/silodem_history_pair]   (default build/silodem_history_pair;
#   build it with: cmake --build build --target silodem_history_pair, SILODEM_BUILD_BENCHMARKS=ON)
#   env: TOL=1e-10 (the largest allowed max|difference| / max|LAMMPS| of F_t, F_n and the torques),
#        KERNELS="scalar compact" (the pair scenarios run through each; the wall has one law)
# Needs: lmp (Debian lammps, GRANULAR package) and python3: apt-get install -y lammps
#
# Each scenario drives the same prescribed path in both programs (LAMMPS: fix move, no time integrator; silodem:
# positions, velocities and spins set each step, then one force evaluation with the spring advanced by dt) and
# compares every step's force and torque, step 0 (the initial forces, no advance) included:
#   slide  two equal disks (d = 1) at overlap 1e-3, the upper one moved along the tangent at 0.1 for 500 steps
#          (sticks, then slides at |F_t| = mu F_n), then back for 500 (unloads, slides the other way); the path
#          is a straight line, so the overlap falls to 0.99e-3 at its far end
#   rotate disks d = 1 and 1.1 at overlap 0.01 turned rigidly about their midpoint, one turn in 2 time units
#          (20000 steps), spinning with the pair: the contact points slip at overlap * omega, the spring turns
#          with the pair (LAMMPS's projection of xi into the tangent plane), sticks, then slides
#   bounce as slide, without the reversal and spinning at -0.1, rising and falling by 2e-3 every 1000 steps
#          (3 times): the contact opens (the spring forgotten) and forms again, with normal velocity (the dashpot)
#   wall   a disk (d = 1) on the base at overlap 1e-3 spinning at 0.1, slid along it at 0.1 for 500 steps and
#          back for 1000 (fix wall/gran hooke/history yplane; silodem's add_wall_forces on the closed base)
# Parameters: silodem's defaults (k_n 1e6, e 0.9, mu 0.4, eta_t/eta_n 0.5, dt 1e-4) and k_t = 2/7 k_n.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
prog=${1:-$here/../build/silodem_history_pair}
tol=${TOL:-1e-10}
kernels=${KERNELS:-"scalar compact"}
prog=$(realpath -e "$prog" 2>/dev/null || echo "$prog")  # the script changes directory
[ -x "$prog" ] || { echo "compare_lammps_history.sh: no silodem_history_pair at $prog (pass its path)" >&2; exit 2; }
command -v lmp >/dev/null ||
  { echo "compare_lammps_history.sh: lmp not found (apt-get install -y lammps)" >&2; exit 2; }
work=$(mktemp -d /tmp/silodem_history_vs_lammps.XXXXXX)
cd "$work"
export OMP_NUM_THREADS=1

kn=1.0e6 kt=285714.28571428571 e=0.9 ratio=0.5 mu=0.4 dt=1.0e-4
law_silodem=(--set contact.k_n=$kn --set contact.k_t=$kt --set contact.e_p=$e --set contact.e_w=$e
  --set contact.mu_p=$mu --set contact.mu_w=$mu --set contact.eta_t_ratio=$ratio --set time.dt=$dt)
law_lammps=(-var kn $kn -var kt $kt -var e $e -var ratio $ratio -var mu $mu -var dt $dt)
# name kind deck path (NAME VALUE pairs, the decks' variables and the driver's options alike)
scenarios=(
  "slide pair in.history_pair r1 0.5 r2 0.5 delta 1e-3 v 0.1 spin 0.0 n1 500 nrun 1000"
  "rotate pair in.history_pair r1 0.5 r2 0.55 delta 0.01 period 2.0 nrun 20000"
  "bounce pair in.history_pair r1 0.5 r2 0.5 delta 1e-3 v 0.1 spin -0.1 period 0.1 nrun 3000"
  "wall wall in.history_wall r1 0.5 delta 1e-3 x0 5.0 v 0.1 spin 0.1 n1 500 nrun 1500"
)
echo "silodem: $prog; LAMMPS: $(lmp -h | sed -n 's/^Large-scale[^-]*- //p' | head -1); tolerance $tol"
status=0
for sc in "${scenarios[@]}"; do
  read -r name kind deck rest <<<"$sc"
  read -ra kv <<<"$rest"
  lvars=() sopts=()
  for ((k = 0; k < ${#kv[@]}; k += 2)); do
    lvars+=(-var "${kv[k]}" "${kv[k + 1]}")
    sopts+=("--${kv[k]}" "${kv[k + 1]}")
  done
  scen=()
  [ "$kind" = pair ] && scen=(-var scen "$name")
  lmp -in "$here/lammps/$deck" -log "log.$name" -screen none "${scen[@]}" "${law_lammps[@]}" "${lvars[@]}" \
    -var out "dump.$name" >/dev/null
  ks=$kernels
  [ "$kind" = wall ] && ks=scalar  # the wall law has no kernel: add_wall_forces
  for k in $ks; do
    "$prog" "$name" --kernel "$k" "${law_silodem[@]}" "${sopts[@]}" >"silodem.$name.$k.csv"
    label="$name ($([ "$kind" = wall ] && echo add_wall_forces || echo "$k"))"
    python3 "$here/compare_lammps_history.py" "$label" "silodem.$name.$k.csv" "dump.$name" "$kind" "$mu" "$tol" ||
      status=1
  done
done
echo "series and logs: $work"
exit $status
