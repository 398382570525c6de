#!/usr/bin/env bash
# Plans through a real Slurm: starts munged, slurmctld and slurmd on this machine (one node on the
# loopback, tests/cluster/slurm_cluster.sh), runs one scenario, stops the daemons it started.
#
#   tests/cluster/run.sh SCENARIO IBDEM
#
#   label           the verification label's plan with sbatch --wait, collected, equal to a local
#                   ibdem verify of the label (tests/compare_reports.py); prints the figures
#                   (wall times, submit-to-start and dispatch gaps, plan directory size). The
#                   label without the three benchmarks of most lattice work (C3, B4, B5: a third
#                   of its run time, run twice here); FULL=1 takes the whole label
#   tune            D2's delta_max/R sweep at the verification resolution as a tune plan, collected,
#                   equal to the local ibdem tune
#   scancel         a running task cancelled: collect names it, exits 1 and writes no report;
#                   resubmit.sbatch holds exactly it and re-runs only it; the report then equals
#                   the local one
#   diverge         a tune value whose run diverges: its task exits 3, collect reports that run's
#                   failure (as the local tune does) and names it, and the report equals the local one
#   slurmd-restart  slurmd stopped before the plan is submitted: nothing starts; once it is back
#                   the queued tasks run and the report equals the local one
#   ranks           B2's case as a tune plan over run.ranks = 1, 2: the array asks for 2 tasks,
#                   the 2-rank task runs through srun (PMIx) on two processes, and its outputs
#                   equal the 1-rank task's byte for byte; the report equals the local tune's
#
# Exit 0 if the scenario held, 1 otherwise (with the reason); 1 with one line naming what is
# missing where a cluster cannot be started (no root, no Slurm or munge). KEEP=1 keeps the
# temporary directory (daemons' logs, plans, reports).
set -euo pipefail
scenario=${1:?usage: run.sh label|tune|scancel|diverge|slurmd-restart|ranks IBDEM}
ibdem=$(realpath "${2:?usage: run.sh SCENARIO IBDEM}")
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
# shellcheck source=slurm_cluster.sh
source "$here/slurm_cluster.sh"
cluster_requirements

work=$(mktemp -d /tmp/ibdem-cluster.XXXXXX)
finish() {
  cluster_stop
  if [ "${KEEP:-0}" = 1 ]; then echo "cluster test: kept $work"; else rm -rf "$work"; fi
}
trap finish EXIT
export IBDEM_SOURCE_DIR=$src
cd "$work"

fail() {
  echo "cluster test ($scenario): FAIL: $*" >&2
  exit 1
}
say() { echo "cluster test ($scenario): $*"; }
now() { date +%s.%N; }
elapsed() { python3 -c "print(f'{$2 - $1:.1f}')"; }
queue_empty() { [ -z "$(squeue -h -j "$1" 2>/dev/null)" ]; }
compare() { python3 "$src/tests/compare_reports.py" "$1" "$2" || fail "the collected report differs from the local one"; }

# collect PLAN OUT EXPECTED_EXIT: runs ibdem collect, keeps its stderr in $work/collect.err.
collect() {
  local rc=0
  "$ibdem" collect "$1" --out "$2" 2>"$work/collect.err" || rc=$?
  cat "$work/collect.err"
  [ "$rc" -eq "$3" ] || fail "ibdem collect exited $rc, expected $3"
}

scenario_label() {
  local only=() id rest
  if [ "${FULL:-0}" != 1 ]; then
    while read -r id _ rest; do
      case "$id" in ID | C3 | B4 | B5) ;; *) [[ "$rest" == *verification:* ]] && only+=(--only "$id") ;; esac
    done < <("$ibdem" verify --list)
    [ "${#only[@]}" -gt 20 ] || fail "ibdem verify --list gave only $(( ${#only[@]} / 2 )) benchmarks of the label"
  fi
  "$ibdem" verify --label verification "${only[@]}" --plan plan --quiet
  say "plan directory: $(du -sk plan | cut -f1) KiB before the runs, $(find plan -type f | wc -l) files"
  local t0 t1 t2 t3
  t0=$(now)
  sbatch --wait --quiet plan/submit.sbatch || fail "sbatch --wait: a task failed"
  t1=$(now)
  say "plan directory: $(du -sk plan | cut -f1) KiB after the runs"
  collect plan slurm-report 0
  t2=$(now)
  "$ibdem" verify --label verification "${only[@]}" --out local-report --quiet || fail "the local verify failed"
  t3=$(now)
  compare local-report slurm-report
  say "verification label through Slurm: $(elapsed "$t0" "$t1") s from sbatch to its return, then $(elapsed "$t1" "$t2") s of collect; local ibdem verify: $(elapsed "$t2" "$t3") s"
  python3 "$here/task_times.py" plan "$t0"
}

scenario_tune() {
  local args=(verification/cases/dkt.json --set domain.cells_across_width=150 --param contact.delta_max_over_radius
              --values 0.001,0.002,0.003,0.004,0.005 --metric metrics.kissing_time:0.05
              --metric metrics.drafting_time:0.05 --metric series:y_1:0.05)
  (cd "$src" && "$ibdem" tune "${args[@]}" --plan "$work/plan" --quiet)
  local t0 t1 t2 t3
  t0=$(now)
  sbatch --wait --quiet plan/submit.sbatch || fail "sbatch --wait: a task failed"
  t1=$(now)
  collect plan slurm-report 0
  t2=$(now)
  (cd "$src" && "$ibdem" tune "${args[@]}" --out "$work/local-report" --quiet) || fail "the local tune failed"
  t3=$(now)
  compare local-report slurm-report
  say "tune sweep (5 values of delta_max/R, dkt at 150 cells) through Slurm: $(elapsed "$t0" "$t1") s from sbatch to its return, then $(elapsed "$t1" "$t2") s of collect; local ibdem tune: $(elapsed "$t2" "$t3") s"
  grep -F "Recommendation" slurm-report/TUNE.md || true
  python3 "$here/task_times.py" plan "$t0"
}

scenario_scancel() {
  "$ibdem" verify --label verification --only dkt_convergence --plan plan --quiet
  local job
  job=$(sbatch --parsable plan/submit.sbatch)
  # Task 0 is the longest run (the plan numbers them longest first): cancelled a second into it.
  wait_for "task 0 to start" 120 test -e plan/runs/0/started.json
  sleep 1
  scancel "${job}_0"
  wait_for "the job array to leave the queue" 300 queue_empty "$job"
  [ ! -e plan/runs/0/status.json ] && [ ! -e plan/runs/0/out/summary.json ] ||
    fail "task 0 finished before it was cancelled (no mid-run cancellation)"
  collect plan slurm-report 1
  grep -q "task 0 (dkt_convergence \[.*\]): unfinished" "$work/collect.err" || fail "collect did not name task 0"
  [ "$(grep -c '^ibdem collect: task' "$work/collect.err")" -eq 1 ] || fail "collect named other tasks too"
  [ ! -e slurm-report ] || fail "collect wrote a report although a task has no result"
  grep -qx '#SBATCH --array=0' plan/resubmit.sbatch || fail "resubmit.sbatch is not for task 0 alone"
  local before after
  before=$(cat plan/runs/[1-9]*/status.json | md5sum)
  sbatch --wait --quiet plan/resubmit.sbatch || fail "the resubmitted task failed"
  after=$(cat plan/runs/[1-9]*/status.json | md5sum)
  [ "$before" = "$after" ] || fail "resubmit.sbatch re-ran other tasks than task 0"
  collect plan slurm-report 0
  [ ! -e plan/resubmit.sbatch ] || fail "a stale resubmit.sbatch survived a complete collect"
  "$ibdem" verify --label verification --only dkt_convergence --out local-report --quiet || fail "the local verify failed"
  compare local-report slurm-report
  say "task 0 cancelled mid-run, named by collect, re-run alone by resubmit.sbatch; report equal to the local one"
}

scenario_diverge() {
  # A Poiseuille channel of 8 cells: a body force of 1000 drives its lattice Mach number above
  # the limit within 200 steps (tests/bad_inputs.md, divergence), 0.1 and 0.2 run to the end.
  cat >case.json <<'EOF'
{ "name": "channel", "domain": { "width": 1.0, "height": 0.5, "cells_across_width": 8, "periodic": ["y"] },
  "fluid": { "density": 1.0, "kinematic_viscosity": 0.1, "tau": 0.8, "body_force": [0.0, 0.1] },
  "run": { "end_time": 20.0, "output_interval": 0.5 } }
EOF
  local args=(case.json --param fluid.body_force.1 --values 0.1,0.2,1000 --metric lattice.steps)
  "$ibdem" tune "${args[@]}" --plan plan --quiet
  local k rc=0
  k=$(python3 -c "import json; print([j['index'] for j in json.load(open('plan/plan.json'))['jobs'] if j['value'] == 1000][0])")
  sbatch --wait --quiet plan/submit.sbatch || rc=$?
  [ "$rc" -ne 0 ] || fail "sbatch --wait reported success although a task diverged"
  grep -q '"exit_code": 3' "plan/runs/$k/status.json" || fail "task $k did not exit 3"
  grep -q "diverged at step" plan/logs/task-"$k".job-*.err || fail "the task's Slurm error file lacks the divergence"
  collect plan slurm-report 1
  grep -q "task $k (channel \[fluid.body_force.1=1000\]): failed (exit 3): diverged at step" "$work/collect.err" ||
    fail "collect did not name task $k's divergence"
  grep -q "run failed: diverged at step" slurm-report/TUNE.md || fail "TUNE.md does not report the run's failure"
  grep -qx "#SBATCH --array=$k" plan/resubmit.sbatch || fail "resubmit.sbatch is not for task $k alone"
  "$ibdem" tune "${args[@]}" --out local-report --quiet || fail "the local tune failed"
  compare local-report slurm-report
  say "task $k exited 3; collect reported that run's failure, the report equals the local tune's"
}

scenario_slurmd_restart() {
  "$ibdem" verify --label verification --only poiseuille --plan plan --quiet
  slurmd_stop
  local job
  job=$(sbatch --parsable plan/submit.sbatch)
  sleep 8
  ! queue_empty "$job" || fail "the job left the queue while slurmd was down"
  ! compgen -G "plan/runs/*/started.json" >/dev/null || fail "a task started while slurmd was down"
  say "slurmd down: $(squeue -h -j "$job" | wc -l) line(s) queued, no task started"
  slurmd_start
  wait_for "the queued tasks to run once slurmd is back" 300 queue_empty "$job"
  collect plan slurm-report 0
  "$ibdem" verify --label verification --only poiseuille --out local-report --quiet || fail "the local verify failed"
  compare local-report slurm-report
  say "the tasks queued while slurmd was down ran once it was back; report equal to the local one"
}

scenario_ranks() {
  local args=(verification/cases/taylor_green.json --set domain.cells_across_width=33 --set run.end_time=0.5
              --set "run.field_output=[0.5]" --param run.ranks --values 1,2 --metric metrics.l2_error_velocity:0.01)
  (cd "$src" && "$ibdem" tune "${args[@]}" --plan "$work/plan" --quiet)
  grep -qx '#SBATCH --ntasks=2' plan/submit.sbatch || fail "submit.sbatch does not ask for 2 tasks"
  sbatch --wait --quiet plan/submit.sbatch || fail "sbatch --wait: a task failed"
  collect plan slurm-report 0
  local one two
  one=$(python3 -c "import json; print([j['index'] for j in json.load(open('plan/plan.json'))['jobs'] if j['ranks'] == 1][0])")
  two=$(python3 -c "import json; print([j['index'] for j in json.load(open('plan/plan.json'))['jobs'] if j['ranks'] == 2][0])")
  python3 - "plan/runs/$one/out" "plan/runs/$two/out" <<'PY' || fail "the 2-rank run differs from the 1-rank run"
import json, sys, filecmp, os
a, b = sys.argv[1:3]
pa, pb = (json.load(open(os.path.join(d, "summary.json"))).pop("performance") for d in (a, b))
assert pb["ranks"] == 2 and pb["decomposition"] == [1, 2, 1], pb
sa, sb = (json.load(open(os.path.join(d, "summary.json"))) for d in (a, b))
for s in (sa, sb): s.pop("performance")
assert sa == sb, "summary.json outside performance"
for f in ["timeseries.csv"] + ["fields/" + n for n in sorted(os.listdir(os.path.join(a, "fields")))]:
    assert filecmp.cmp(os.path.join(a, f), os.path.join(b, f), shallow=False), f
PY
  (cd "$src" && "$ibdem" tune "${args[@]}" --out "$work/local-report" --quiet) || fail "the local tune failed"
  compare local-report slurm-report
  say "task $two ran on 2 ranks through srun, its outputs equal task $one's (1 rank) byte for byte; the report equals the local tune's"
}

cluster_start "$work/cluster"
say "one-node cluster up: $(sinfo -h -N -o '%N %c CPUs %m MB')"
case "$scenario" in
  label) scenario_label ;;
  tune) scenario_tune ;;
  scancel) scenario_scancel ;;
  diverge) scenario_diverge ;;
  slurmd-restart) scenario_slurmd_restart ;;
  ranks) scenario_ranks ;;
  *) fail "unknown scenario (allowed: label, tune, scancel, diverge, slurmd-restart, ranks)" ;;
esac
say "PASS"
