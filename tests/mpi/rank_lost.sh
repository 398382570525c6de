#!/usr/bin/env bash
# A rank killed in the middle of a run on several processes (ctest label mpi):
#   rank_lost.sh IBDEM CASE.json OUT RANKS VICTIM [-- --set ...]
# runs CASE straight through on one process; then on RANKS ranks with checkpoints, and once the
# first checkpoint is on disk kills rank VICTIM with SIGKILL. The job must end (not hang) with a
# failure, with exactly one line of ibdem naming the rank and the step (and, when rank 0 lived to
# write it, the last checkpoint's step), no summary.json or timeseries.csv, and a checkpoint that
# a resumed run on one process finishes from with the straight run's bytes.
set -euo pipefail
# shellcheck source=common.sh
source "$(dirname "$0")/common.sh"
ibdem=$1 case=$2 out=$3 ranks=$4 victim=$5
shift 5
split_arguments "$@"

straight_run

# The process of rank $1 of the run writing to $out/killed (by its command line and environment).
pid_of_rank() {
  local p
  for p in /proc/[0-9]*; do
    tr '\0' ' ' < "$p/cmdline" 2> /dev/null | grep -q -- "--out $out/killed " || continue
    tr '\0' '\n' < "$p/environ" 2> /dev/null | grep -qx "OMPI_COMM_WORLD_RANK=$1" || continue
    basename "$p"
    return 0
  done
  return 1
}

"$mpirun" -n "$ranks" "$ibdem" run "$case" --out "$out/killed" --quiet --threads 1 "${sets[@]}" \
  2> "$out/killed.err" &
job=$!
for _ in $(seq 600); do
  [ -e "$out/killed/checkpoint.bin" ] && break
  sleep 0.1
done
[ -e "$out/killed/checkpoint.bin" ] || { kill "$job"; echo "no checkpoint within 60 s"; exit 1; }
pid=$(pid_of_rank "$victim") || { kill "$job"; echo "rank $victim not found (the run ended?)"; exit 1; }
kill -KILL "$pid"
rc=0
wait "$job" || rc=$?
[ "$rc" -ne 0 ] || { cat "$out/killed.err"; echo "the job with a killed rank exited 0"; exit 1; }

lines=$(grep '^ibdem: ' "$out/killed.err" || true)
[ "$(printf '%s\n' "$lines" | grep -c .)" -eq 1 ] || { cat "$out/killed.err"; echo "not one line from ibdem"; exit 1; }
pattern="^ibdem: rank $victim of $ranks ended during the run \(its process is gone\) after step ([0-9]+); "
[[ $lines =~ $pattern ]] || { echo "$lines"; echo "the line does not name rank $victim of $ranks and a step"; exit 1; }
step=${BASH_REMATCH[1]}
if [[ $lines =~ checkpoint\ of\ step\ ([0-9]+)$ ]]; then
  [ "${BASH_REMATCH[1]}" -le "$step" ] || { echo "$lines"; echo "checkpoint after the step"; exit 1; }
fi
[ ! -e "$out/killed/summary.json" ] && [ ! -e "$out/killed/timeseries.csv" ] ||
  { ls "$out/killed"; echo "the killed run wrote outputs"; exit 1; }
echo "rank $victim of $ranks killed: exit $rc, one line ($lines), no outputs"

cp -r "$out/killed" "$out/resumed"
"$ibdem" run "$case" --out "$out/resumed" --resume --quiet --threads 1 "${sets[@]}"
same_outputs "$out/straight" "$out/resumed"
echo "resumed on one process from its checkpoint: timeseries.csv, fields and summary.json equal the straight run's"
