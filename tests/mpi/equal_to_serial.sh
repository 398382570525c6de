#!/usr/bin/env bash
# ibdem run under mpirun against the serial run of the same case (ctest label mpi):
#   equal_to_serial.sh IBDEM CASE.json OUT RANKS... [-- --set KEY=VALUE ...]
# runs CASE once on one process, then on each of RANKS (n, or n:BLOCKS for a given
# run.decomposition such as 3:[3,1]) with 1 and 2 threads a rank, and requires timeseries.csv,
# every file under fields/ and summary.json outside "performance" to be byte-identical to the
# serial run's. Prints one line per run; exits 1 at the first difference.
set -euo pipefail
ibdem=$1 case=$2 out=$3
shift 3
# shellcheck source=common.sh
source "$(dirname "$0")/common.sh"
split_arguments "$@"

rm -rf "$out"
mkdir -p "$out"
"$ibdem" run "$case" --out "$out/serial" --quiet --threads 1 "${sets[@]}"
for spec in "${counts[@]}"; do
  n=${spec%%:*}
  extra=()
  [ "$spec" != "$n" ] && extra=(--set "run.decomposition=${spec#*:}")
  for t in 1 2; do
    dir="$out/ranks$n-threads$t"
    "$mpirun" -n "$n" "$ibdem" run "$case" --out "$dir" --quiet --threads "$t" "${sets[@]}" "${extra[@]}"
    blocks=$("$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["performance"].get("decomposition"))' "$dir/summary.json")
    same_outputs "$out/serial" "$dir"
    echo "$spec ranks (blocks $blocks), $t threads each: timeseries.csv, fields and summary.json equal the serial run's"
  done
done
