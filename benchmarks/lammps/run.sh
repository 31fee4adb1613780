#!/usr/bin/env bash
# Time LAMMPS (and, if installed, LIGGGHTS) on forcechain's reference system: 2000
# polydisperse frictional disks between four walls of unit disks, gran/hooke/history,
# one MPI rank, one OpenMP thread.  `forcechain bench` runs this script and divides
# its numbers by its own; README.md in this directory explains the files.
#
#   bash benchmarks/lammps/run.sh              # needs: apt-get install -y lammps
#
# Environment (all optional):
#   NSTEPS=20000      timed steps per case
#   REPS=3            runs per case; the printed time is their median
#   LMP=lmp           the LAMMPS binary
#   LIGGGHTS_BIN=liggghts   LIGGGHTS binary for the extra case; "" skips it
#   LMPVARS=          extra "-var NAME VALUE" options for every run (params.in)
#   OUT=              directory for logs and the dense state (default: a temporary one,
#                     removed after a successful run and kept after a failed one)
#   EXTRA=1           also time both LAMMPS cases with the walls held still
#
# Output: first the untimed preparation of the dense state, then one line per case
#   lammps_dilute    N=2000 steps=20000 seconds=1.234 ns_per_atom_step=30.9   (runs: ...)
# with N the interior disks (the wall disks are not counted), seconds the median
# "Loop time" of the REPS runs and ns_per_atom_step = seconds / (N x steps) x 1e9.
# The runs go one after the other, never two at once.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cd "$here"
export OMP_NUM_THREADS=1

LMP=${LMP:-lmp}
LIGGGHTS_BIN=${LIGGGHTS_BIN-liggghts}
NSTEPS=${NSTEPS:-20000}
REPS=${REPS:-3}
LMPVARS=${LMPVARS:-}
N=2000   # interior disks, as params.in
if ! command -v "$LMP" > /dev/null; then
  echo "LAMMPS binary '$LMP' not found: apt-get install -y lammps, or set LMP" >&2
  exit 1
fi

if [ -z "${OUT:-}" ]; then
  OUT=$(mktemp -d "${TMPDIR:-/tmp}/forcechain_lammps.XXXXXX")
  trap 'status=$?; if [ $status = 0 ]; then rm -rf "$OUT"; else echo "logs kept in $OUT" >&2; fi' EXIT
fi
mkdir -p "$OUT"

# LAMMPS prints "Loop time of T on P procs for S steps ..." after each run; the timed
# run is the last one of its log
loop_seconds() { awk '/^Loop time of/ { t = $4 } END { print t }' "$1"; }
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

# time_case NAME COMMAND...: REPS runs of COMMAND, one summary line
time_case() {
  local name=$1; shift
  local runs=() rep log t
  for rep in $(seq 1 "$REPS"); do
    log="$OUT/$name.$rep.out"
    if ! "$@" > "$log" 2>&1; then
      echo "$name: run $rep failed (log: $log)" >&2
      return 1
    fi
    t=$(loop_seconds "$log")
    if [ -z "$t" ]; then
      echo "$name: no Loop time in $log" >&2
      return 1
    fi
    runs+=("$t")
  done
  local med
  med=$(printf '%s\n' "${runs[@]}" | median)
  awk -v name="$name" -v n="$N" -v steps="$NSTEPS" -v t="$med" -v runs="${runs[*]}" 'BEGIN {
    printf "%-16s N=%d steps=%d seconds=%.3f ns_per_atom_step=%.1f   (runs: %s s)\n",
      name, n, steps, t, t / (n * steps) * 1e9, runs }'
}

lmp_run() { "$LMP" -nocite -log none "$@" $LMPVARS; }

# untimed: the dense state (dense.restart, dense.data) in $OUT
if ! lmp_run -in in.prep_dense -var statedir "$OUT" > "$OUT/prep_dense.out" 2>&1; then
  echo "preparing the dense state failed (log: $OUT/prep_dense.out)" >&2
  exit 1
fi

time_case lammps_dilute lmp_run -in in.dilute -var nsteps "$NSTEPS"
time_case lammps_dense  lmp_run -in in.dense  -var nsteps "$NSTEPS" -var statedir "$OUT"
if [ "${EXTRA:-0}" = 1 ]; then
  # diagnostic only: the same two cases with no fix move on the walls
  time_case lammps_dilute_staticwalls lmp_run -in in.dilute -var nsteps "$NSTEPS" -var wallmove 0
  time_case lammps_dense_staticwalls  lmp_run -in in.dense  -var nsteps "$NSTEPS" -var statedir "$OUT" -var wallmove 0
fi
if [ -n "$LIGGGHTS_BIN" ] && command -v "$LIGGGHTS_BIN" > /dev/null; then
  time_case liggghts_dense "$LIGGGHTS_BIN" -nocite -log none -in in.liggghts_dense \
    -var nsteps "$NSTEPS" -var statedir "$OUT" $LMPVARS
fi
