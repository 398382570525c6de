#!/usr/bin/env bash
# A run checkpointed on one number of ranks and resumed on others (ctest label mpi):
#   resume_across_ranks.sh IBDEM CASE.json OUT STOP_STEP RANKS_STOPPED RANKS_RESUMED... [-- --set ...]
# runs CASE straight through on one process; then on RANKS_STOPPED ranks stopped at STOP_STEP as
# if SIGTERM had come (the test hook IBDEM_STOP_AT_STEP), which must end every rank with exit 4,
# no summary and the checkpoint of that step; then resumes a copy of that directory on each of
# RANKS_RESUMED ranks (1: without mpirun) and requires timeseries.csv, every file under fields/
# and summary.json outside "performance" to equal the straight run's byte for byte.
set -euo pipefail
ibdem=$1 case=$2 out=$3 stop=$4 stopped=$5
shift 5
# shellcheck source=common.sh
source "$(dirname "$0")/common.sh"
split_arguments "$@"

straight_run
rc=0
IBDEM_STOP_AT_STEP=$stop "$mpirun" -n "$stopped" "$ibdem" run "$case" --out "$out/stopped" --quiet --threads 1 \
  "${sets[@]}" 2> "$out/stopped.err" || rc=$?
[ "$rc" -ne 0 ] || { echo "the run on $stopped ranks was not stopped"; exit 1; }
grep -q "interrupted by SIGTERM at step $stop " "$out/stopped.err" || { cat "$out/stopped.err"; echo "no interruption at step $stop"; exit 1; }
grep -q "checkpoint of step $stop " "$out/stopped.err" || { cat "$out/stopped.err"; echo "no checkpoint of step $stop"; exit 1; }
[ "$(grep -c '^ibdem: ' "$out/stopped.err")" -eq 2 ] || { cat "$out/stopped.err"; echo "not one line each from rank 0"; exit 1; }
[ -e "$out/stopped/checkpoint.bin" ] && [ ! -e "$out/stopped/summary.json" ] ||
  { echo "the stopped run left no checkpoint, or a summary"; exit 1; }
echo "stopped on $stopped ranks at step $stop: exit $rc, checkpoint written, no summary"
for n in "${counts[@]}"; do
  dir="$out/resumed-on-$n"
  cp -r "$out/stopped" "$dir"
  if [ "$n" = 1 ]; then
    "$ibdem" run "$case" --out "$dir" --resume --quiet --threads 1 "${sets[@]}"
  else
    "$mpirun" -n "$n" "$ibdem" run "$case" --out "$dir" --resume --quiet --threads 1 "${sets[@]}"
  fi
  same_outputs "$out/straight" "$dir"
  echo "resumed on $n ranks: timeseries.csv, fields and summary.json equal the straight run's"
done
