#!/usr/bin/env bash
# compare_outputs.sh: the behaviour-identity check for refactors (issue 9): runs two silodem binaries on the same runs
# and compares their outputs byte for byte. Owns the list of runs and of the files that must match; nothing else.
set -euo pipefail

usage() {
  cat >&2 <<'EOF'
usage: compare_outputs.sh BASE_BIN NEW_BIN [WORKDIR]

For every contact kernel BASE_BIN supports here (`BASE_BIN kernels`) at 1 and 2 threads, runs both binaries
(`run --kernel K --threads T`) on
  quick  configs/quick.toml as it is (N = 2150), and
  large  configs/quick.toml with N = 10920 (every OpenMP split forks: > 4096 grains and > 8192 candidate
         pairs per thread), a fill of a fixed 30000 steps, exit depth 1, 15000 transient + 15000 recorded steps,
then compares the two run folders byte for byte: every file (config.toml, discharge.csv, fields.h5,
tables/*.csv, any other) except summary.json, of which state_hash and every key but the wall-time ones
(wall_seconds, particle_steps_per_second, sampling_overhead, analysis.sample_seconds) must match.
One line per (config, kernel, threads): IDENTICAL, or DIFFERENT with the files that differ.
Exit 0 if all are identical, 1 if any differ or a run fails, 2 on bad usage.
Run folders and logs go to WORKDIR (default: a new temporary folder); identical pairs' run folders are removed
unless COMPARE_KEEP=1. 1-thread runs of the two binaries run side by side, 2-thread runs one at a time.
Takes ~3 min on 2 idle cores (4 kernels). COMPARE_KERNELS="avx2 compact" compares those kernels only.
EOF
  exit 2
}

[[ $# -ge 2 && $# -le 3 ]] || usage
for b in "$1" "$2"; do
  [[ -f "$b" && -x "$b" ]] || { echo "compare_outputs.sh: not an executable file: $b" >&2; exit 2; }
done
abs() { (cd "$(dirname "$1")" && printf '%s/%s\n' "$(pwd)" "$(basename "$1")"); }
BASE_BIN=$(abs "$1")
NEW_BIN=$(abs "$2")
CONFIGS="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../configs" && pwd)"
if [[ $# -eq 3 ]]; then
  mkdir -p "$3"
  WORKDIR=$(cd "$3" && pwd)
else
  WORKDIR=$(mktemp -d "${TMPDIR:-/tmp}/silodem-compare.XXXXXX")
fi

# Nothing from the caller's environment may pick the kernel or the thread team.
unset DEM_KERNEL OMP_NUM_THREADS OMP_DYNAMIC OMP_THREAD_LIMIT OMP_PROC_BIND OMP_PLACES
export OMP_DYNAMIC=false

# The runs: name, config, overrides.
CASES=(quick large)
declare -A CASE_CONFIG=([quick]="$CONFIGS/quick.toml" [large]="$CONFIGS/quick.toml")
declare -A CASE_ARGS=(
  [quick]=""
  [large]="--set particles.count=10920 --set silo.orifice_width=14 --set silo.exit_depth=1
           --set fill.min_steps=30000 --set fill.ke_threshold=1e6
           --set run.transient_steps=15000 --set run.steps=15000"
)
THREADS=(1 2)
for c in "${CASES[@]}"; do
  [[ -f "${CASE_CONFIG[$c]}" ]] || { echo "compare_outputs.sh: missing config ${CASE_CONFIG[$c]}" >&2; exit 2; }
done

supported_kernels() {  # the names with supported = yes in `BIN kernels`
  "$1" kernels | awk 'NR > 1 && $2 == "yes" { print $1 }'
}
mapfile -t KERNELS < <(supported_kernels "$BASE_BIN")
mapfile -t NEW_KERNELS < <(supported_kernels "$NEW_BIN")
[[ ${#KERNELS[@]} -gt 0 ]] || { echo "compare_outputs.sh: $BASE_BIN kernels lists no supported kernel" >&2; exit 2; }
if [[ -n "${COMPARE_KERNELS:-}" ]]; then  # a quicker check of some kernels only
  for k in $COMPARE_KERNELS; do
    [[ " ${KERNELS[*]} " == *" $k "* ]] || { echo "compare_outputs.sh: COMPARE_KERNELS: $k is not supported by $BASE_BIN" >&2; exit 2; }
  done
  read -r -a KERNELS <<<"$COMPARE_KERNELS"
  NEW_KERNELS=("${KERNELS[@]}")
fi

echo "base:    $BASE_BIN"
echo "new:     $NEW_BIN"
echo "workdir: $WORKDIR"
echo "kernels: ${KERNELS[*]}"
failures=0
if [[ "${KERNELS[*]}" != "${NEW_KERNELS[*]}" ]]; then
  echo "kernels: DIFFERENT (new binary supports: ${NEW_KERNELS[*]:-none})"
  failures=$((failures + 1))
fi

# run BIN DIR CASE KERNEL THREADS: one run into DIR (log next to it); exit code in DIR.rc.
run() {
  local bin=$1 dir=$2 case=$3 kernel=$4 threads=$5 rc=0
  rm -rf "$dir"
  # shellcheck disable=SC2086  # CASE_ARGS holds whitespace-separated options on purpose
  "$bin" run "${CASE_CONFIG[$case]}" --out "$dir" --kernel "$kernel" --threads "$threads" ${CASE_ARGS[$case]} \
    > "$dir.log" 2>&1 || rc=$?
  echo "$rc" > "$dir.rc"
}

# summary.json without the wall-time keys (summary.dump(2): one key a line, wall_seconds a nested block) and
# without the provenance keys, which name the build, host and moment of a run rather than its result.
PROVENANCE_KEYS='version|git_commit|compiler|compiler_flags|build_type|cpu_model|os_kernel|host|started_utc|command_line'
summary_without_times() {
  sed -e '/"wall_seconds": {/,/}/d' -e '/"command_line": \[/,/\]/d' \
      -e '/"particle_steps_per_second":/d' -e '/"sampling_overhead":/d' -e '/"sample_seconds":/d' \
      -E -e "/^  \"($PROVENANCE_KEYS)\":/d" "$1"
}
# fields.h5 of two builds: every dataset and attribute equal but the build-stable provenance attributes of the
# root (silodem_version, git_commit, compiler), which name the build. Same bytes need no look inside.
same_fields_h5() {
  cmp -s "$1" "$2" && return 0
  /usr/bin/python3 - "$1" "$2" <<'PY'
import sys, h5py, numpy as np
skip = {"silodem_version", "git_commit", "compiler"}
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
def attrs(o, root):
    return {k: np.asarray(v).tobytes() for k, v in o.attrs.items() if not (root and k in skip)}
ok = attrs(a, True) == attrs(b, True)
names = []
a.visit(names.append)
other = []
b.visit(other.append)
ok = ok and names == other
for n in names:
    oa, ob = a[n], b[n]
    if isinstance(oa, h5py.Dataset):
        ok = ok and isinstance(ob, h5py.Dataset) and oa.dtype == ob.dtype and oa.shape == ob.shape and \
            np.asarray(oa[()]).tobytes() == np.asarray(ob[()]).tobytes()
    ok = ok and {k: v for k, v in attrs(oa, False).items() if k != "DIMENSION_LIST" and k != "REFERENCE_LIST"} == \
        {k: v for k, v in attrs(ob, False).items() if k != "DIMENSION_LIST" and k != "REFERENCE_LIST"}
sys.exit(0 if ok else 1)
PY
}
state_hash() { sed -n 's/.*"state_hash": *"\([0-9a-fA-F]*\)".*/\1/p' "$1"; }

# compare A B: prints the differing items (empty if identical).
compare() {
  local a=$1 b=$2 diffs=() f
  local ha hb
  ha=$(state_hash "$a/summary.json"); hb=$(state_hash "$b/summary.json")
  [[ -n "$ha" && "$ha" == "$hb" ]] || diffs+=("state_hash($ha vs $hb)")
  cmp -s <(summary_without_times "$a/summary.json") <(summary_without_times "$b/summary.json") ||
    diffs+=("summary.json(non-timing keys)")
  while IFS= read -r f; do
    if [[ ! -f "$a/$f" ]]; then diffs+=("$f(only in new)")
    elif [[ ! -f "$b/$f" ]]; then diffs+=("$f(only in base)")
    elif [[ $f == fields.h5 ]]; then same_fields_h5 "$a/$f" "$b/$f" || diffs+=("$f")
    elif ! cmp -s "$a/$f" "$b/$f"; then diffs+=("$f")
    fi
  done < <( (cd "$a" && find . -type f ! -name summary.json; cd "$b" && find . -type f ! -name summary.json) |
            sed 's|^\./||' | LC_ALL=C sort -u)
  [[ ${#diffs[@]} -eq 0 ]] || echo "${diffs[*]}"
}

t_start=$SECONDS
printf '%-6s %-8s %-7s %s\n' config kernel threads result
for c in "${CASES[@]}"; do
  for k in "${KERNELS[@]}"; do
    for t in "${THREADS[@]}"; do
      d="$WORKDIR/$c/$k-t$t"
      mkdir -p "$d"
      if [[ $t -eq 1 ]]; then  # one core each: the two binaries side by side
        run "$BASE_BIN" "$d/base" "$c" "$k" "$t" &
        pid=$!
        run "$NEW_BIN" "$d/new" "$c" "$k" "$t"
        wait "$pid"
      else
        run "$BASE_BIN" "$d/base" "$c" "$k" "$t"
        run "$NEW_BIN" "$d/new" "$c" "$k" "$t"
      fi
      rc_base=$(cat "$d/base.rc"); rc_new=$(cat "$d/new.rc")
      if [[ $rc_base -ne 0 || $rc_new -ne 0 ]]; then
        result="FAILED (exit codes base $rc_base, new $rc_new; logs in $d/*.log)"
      else
        found=$(compare "$d/base" "$d/new")
        if [[ -z "$found" ]]; then
          result="IDENTICAL"
          [[ "${COMPARE_KEEP:-0}" == 1 ]] || rm -rf "$d/base" "$d/new"
        else
          result="DIFFERENT: $found"
        fi
      fi
      [[ $result == IDENTICAL ]] || failures=$((failures + 1))
      printf '%-6s %-8s %-7s %s\n' "$c" "$k" "$t" "$result"
    done
  done
done
echo "$(( ${#CASES[@]} * ${#KERNELS[@]} * ${#THREADS[@]} )) comparisons, $failures not identical, $((SECONDS - t_start)) s; folders and logs in $WORKDIR"
[[ $failures -eq 0 ]]
