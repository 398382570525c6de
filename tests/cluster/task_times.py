#!/usr/bin/env python3
"""Times of a plan's tasks as they ran through Slurm.

    task_times.py PLAN_DIR SUBMIT_EPOCH_SECONDS

Reads each task's status.json (start and end of the task script) and its run's summary.json
(the run's own wall time) and prints: the span from submission to the last end, the time from
submission to the first start, the dispatch gap of every later task (its start minus the last
end before it: the time a free CPU waited for Slurm to start the next task), and the time a task
spent outside its run (process start, case loading, writing; the script's bookkeeping).
"""
import json
import os
import statistics
import sys


def main():
    plan_dir, submit = sys.argv[1], float(sys.argv[2])
    with open(os.path.join(plan_dir, "plan.json")) as f:
        plan = json.load(f)
    tasks = []
    for job in plan["jobs"]:
        run = os.path.join(plan_dir, "runs", str(job["index"]))
        with open(os.path.join(run, "status.json")) as f:
            st = json.load(f)
        wall = None
        try:
            with open(os.path.join(run, "out", "summary.json")) as f:
                wall = json.load(f)["performance"]["wall_seconds"]
        except (OSError, KeyError, ValueError):
            pass
        tasks.append((st["start"], st["end"], wall))
    tasks.sort()
    ends = sorted(t[1] for t in tasks)
    first_start = tasks[0][0]
    gaps = []
    for start, _, _ in tasks[1:]:
        before = [e for e in ends if e <= start]
        if before:
            gaps.append(start - before[-1])
    outside = [end - start - wall for start, end, wall in tasks if wall is not None]
    print(f"tasks: {len(tasks)}")
    print(f"submit to last end: {max(ends) - submit:.1f} s")
    print(f"submit to first start: {first_start - submit:.2f} s")
    if gaps:
        print(f"dispatch gap (start minus the last end before it): median {statistics.median(gaps):.2f} s, "
              f"mean {statistics.mean(gaps):.2f} s, max {max(gaps):.2f} s")
    print(f"task time outside the run: median {statistics.median(outside):.3f} s, "
          f"max {max(outside):.3f} s; runs' own wall time in all {sum(t[2] or 0 for t in tasks):.1f} s")


if __name__ == "__main__":
    main()
