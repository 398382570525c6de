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
ranks=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do ranks+=("$1"); shift; done
[ $# -gt 0 ] && shift
sets=("$@")
mpirun=${MPIEXEC:-mpiexec}
py=/usr/bin/python3
[ -x "$py" ] || py=python3

# summary.json without its performance section (wall time, ranks, threads differ by design).
strip_performance() {
  "$py" -c 'import json,sys; d=json.load(open(sys.argv[1])); d.pop("performance",None); print(json.dumps(d,sort_keys=True))' "$1"
}

rm -rf "$out"
mkdir -p "$out"
"$ibdem" run "$case" --out "$out/serial" --quiet --threads 1 "${sets[@]}"
serial_summary=$(strip_performance "$out/serial/summary.json")
for spec in "${ranks[@]}"; do
  n=${spec%%:*}
  extra=()
  [ "$spec" != "$n" ] && extra=(--set "run.decomposition=${spec#*:}")
  for t in 1 2; do
    dir="$out/ranks$n-threads$t"
    "$mpirun" -n "$n" "$ibdem" run "$case" --out "$dir" --quiet --threads "$t" "${sets[@]}" "${extra[@]}"
    blocks=$("$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["performance"].get("decomposition"))' "$dir/summary.json")
    cmp "$out/serial/timeseries.csv" "$dir/timeseries.csv"
    if [ -d "$out/serial/fields" ]; then
      for f in "$out/serial/fields"/*; do cmp "$f" "$dir/fields/$(basename "$f")"; done
    fi
    [ "$(strip_performance "$dir/summary.json")" = "$serial_summary" ] || { echo "$dir/summary.json differs"; exit 1; }
    echo "$spec ranks (blocks $blocks), $t threads each: timeseries.csv, fields and summary.json equal the serial run's"
  done
done
