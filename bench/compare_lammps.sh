#!/bin/bash
# compare_lammps.sh -- throughput of LAMMPS and silodem on the same flowing D = 14, N = 10920 silo, one after the other.
# Owns the comparison protocol; not the decks (bench/lammps/, copied from the LAMMPS anchor) or the silodem config.
#
# Usage: bench/compare_lammps.sh [path/to/silodem]      (env: NSTEPS=20000 LAMMPS steps per run, REPS=1; with
#   REPS > 1 a last table gives the medians; KERNELS="fast reference": the kernels measured, by default the first
#   supported kernel of each tier in `silodem kernels` order, i.e. what auto runs and the fastest reference kernel)
# Needs: lmp (Debian lammps, GRANULAR + PYTHON), mpirun, python3-lammps, python3-numpy:
#   apt-get install -y lammps openmpi-bin python3-lammps python3-numpy
#
# LAMMPS: bench/lammps/flow_D14.restart (8 time units after opening), 20k steps with re-insertion, rate =
# N * steps / "Loop time". silodem: bench/silo_flow_D14.toml (own fill, then 5 time units of transient and
# 2 recorded with analysis sampling every 100 steps), rate = summary.json's particle_steps_per_second over
# transient + recorded (the fill is not timed). Measured: 1 core / 1 thread, 2 ranks / 2 threads, two
# silodem members side by side (the ensemble way to use 2 cores; their rates are summed), and
# `silodem ensemble --runs 2 --jobs 2`: particle-steps of every phase (fill included) over its wall time.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
silodem=${1:-$here/../build/silodem}
nsteps=${NSTEPS:-20000}
reps=${REPS:-1}
natoms=10920
silodem=$(realpath -e "$silodem" 2>/dev/null || echo "$silodem")  # the script changes directory
[ -x "$silodem" ] || { echo "compare_lammps.sh: no silodem binary at $silodem (pass its path)" >&2; exit 2; }
command -v lmp >/dev/null || { echo "compare_lammps.sh: lmp not found (apt-get install -y lammps)" >&2; exit 2; }
work=$(mktemp -d /tmp/silodem_vs_lammps.XXXXXX)
cp "$here"/lammps/in.silo "$here"/lammps/reinsert.py "$here"/lammps/flow_D14.restart "$work"/
cd "$work"
export OMP_NUM_THREADS=1

lammps_rate() {  # lammps_rate <ranks> <label>: particle-steps/s from the Loop time line
  local np=$1 lab=$2 cmd=lmp
  [ "$np" -gt 1 ] && cmd="mpirun --allow-run-as-root --oversubscribe -np $np lmp"
  $cmd -in in.silo -log "log.$lab" -screen none -var rin flow_D14.restart -var D 14 -var nrun "$nsteps" \
    -var exitid 0 -var tag bench >/dev/null
  awk -v n=$natoms '/^Loop time of/ {printf "%.4g\n", n * $9 / $4}' "log.$lab"
}
silodem_rate() {  # silodem_rate <dir>
  python3 -c "import json,sys; print('%.4g' % json.load(open(sys.argv[1]))['particle_steps_per_second'])" "$1/summary.json"
}
silodem_run() {  # silodem_run <dir> <threads> <seed> <kernel>; spinning OpenMP threads: futex wake-ups are slow in a VM
  OMP_WAIT_POLICY=active "$silodem" run "$here/silo_flow_D14.toml" --out "$1" --threads "$2" --seed "$3" --kernel "$4" \
    >"$1.log" 2>&1
}

# print_table <rates file> last|all <title>: the table of the file's last line (one rep), or of all its lines:
# median rates, and each ratio the median of its per-rep ratios.
print_table() {
  python3 - "$1" "$2" "$3" <<'EOF'
import statistics, sys
rows = [list(map(float, line.split())) for line in open(sys.argv[1])]
if sys.argv[2] == "last":
    rows = rows[-1:]
title = sys.argv[3]
l1, l2, s1, s2, m1, m2, e = ([r[k] for r in rows] for k in range(7))
m12 = [a + b for a, b in zip(m1, m2)]
med = statistics.median
ratio = lambda a, b: med([x / y for x, y in zip(a, b)])
print("%-44s %14s %8s   (%s)" % ("run (particle-steps/s)", "rate", "ratio", title))
print("%-44s %14.3e %8s" % ("LAMMPS 1 core", med(l1), ""))
print("%-44s %14.3e %8s" % ("LAMMPS 2 MPI ranks", med(l2), ""))
print("%-44s %14.3e %7.2fx" % ("silodem 1 thread          / LAMMPS 1 core", med(s1), ratio(s1, l1)))
print("%-44s %14.3e %7.2fx" % ("silodem 2 threads         / LAMMPS 2 ranks", med(s2), ratio(s2, l2)))
print("%-44s %14.3e %7.2fx" % ("silodem 2 members x 1 th. / LAMMPS 2 ranks", med(m12), ratio(m12, l2)))
print("%-44s %14.3e %7.2fx" % ("ensemble --jobs 2, all phases / LAMMPS 1 core", med(e), ratio(e, l1)))
print("%-44s %14s %7.2fx" % ("silodem 2 threads         / its 1 thread", "", ratio(s2, s1)))
EOF
}

first_of_tier() {  # the first supported kernel whose description names that tier
  "$silodem" kernels | awk -v t="$1 tier" '$2 == "yes" && index($0, t) {print $1; exit}'
}
kernels=${KERNELS:-"$(first_of_tier fast) $(first_of_tier reference)"}
echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc --all) cores; silodem: $silodem ($("$silodem" kernels | awk '$3 == "*" {print $1}') selected by auto); kernels measured: $kernels"
for rep in $(seq 1 "$reps"); do
  l1=$(lammps_rate 1 np1_r$rep)
  l2=$(lammps_rate 2 np2_r$rep)
  for k in $kernels; do
    tag=${k}_r$rep
    silodem_run s1_$tag 1 1 "$k"; s1=$(silodem_rate s1_$tag)
    silodem_run s2_$tag 2 1 "$k"; s2=$(silodem_rate s2_$tag)
    silodem_run m1_$tag 1 1 "$k" & p1=$!
    silodem_run m2_$tag 1 2 "$k" & p2=$!
    wait $p1 $p2
    m1=$(silodem_rate m1_$tag); m2=$(silodem_rate m2_$tag)
    # the machine as a study uses it: an ensemble of 2 members, 2 at a time, every phase (fill included) over the
    # command's wall time
    t0=$(date +%s.%N)
    OMP_WAIT_POLICY=active "$silodem" ensemble "$here/silo_flow_D14.toml" --runs 2 --jobs 2 --quiet --out e_$tag \
      --set "run.kernel=$k" >e_$tag.log 2>&1
    t1=$(date +%s.%N)
    e=$(python3 -c "
import json, sys
t = float(sys.argv[1]) - float(sys.argv[2]); ps = 0
for k in range(2):
    s = json.load(open('e_$tag/member-%03d/summary.json' % k))
    ps += s['particles'] * (s['fill_steps'] + s['transient_steps'] + s['steps'])
print('%.4g' % (ps / t))" "$t1" "$t0")
    echo "$l1 $l2 $s1 $s2 $m1 $m2 $e" >>"rates.$k.txt"
    print_table "rates.$k.txt" last "$k, rep $rep"
  done
done
if [ "$reps" -gt 1 ]; then
  for k in $kernels; do
    print_table "rates.$k.txt" all "$k: median of $reps reps; each ratio the median of the reps' ratios"
  done
fi
echo "logs and summaries: $work"
