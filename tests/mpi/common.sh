# Shared by the scripts of tests/mpi (sourced): after "IBDEM CASE OUT" and the script's own
# positional arguments, the list up to "--" goes to `counts`, what follows it to `sets`
# (--set KEY=VALUE ... for every run); `same_outputs REF DIR` requires DIR's timeseries.csv,
# every file under REF/fields and summary.json outside "performance" (wall time, ranks and
# threads differ by design) to equal REF's byte for byte; `straight_run` makes OUT afresh and
# runs CASE in OUT/straight on one process, the run the others are held to.
mpirun=${MPIEXEC:-mpiexec}
py=/usr/bin/python3
[ -x "$py" ] || py=python3

split_arguments() {
  counts=()
  while [ $# -gt 0 ] && [ "$1" != "--" ]; do counts+=("$1"); shift; done
  [ $# -gt 0 ] && shift
  sets=("$@")
}

strip_performance() {
  "$py" -c 'import json,sys; d=json.load(open(sys.argv[1])); d.pop("performance",None); print(json.dumps(d,sort_keys=True))' "$1"
}

same_outputs() {
  cmp "$1/timeseries.csv" "$2/timeseries.csv"
  if [ -d "$1/fields" ]; then
    for f in "$1/fields"/*; do cmp "$f" "$2/fields/$(basename "$f")"; done
  fi
  [ "$(strip_performance "$2/summary.json")" = "$(strip_performance "$1/summary.json")" ] ||
    { echo "$2/summary.json differs from $1/summary.json outside performance"; exit 1; }
}

straight_run() {
  rm -rf "$out"
  mkdir -p "$out"
  "$ibdem" run "$case" --out "$out/straight" --quiet --threads 1 "${sets[@]}"
}
