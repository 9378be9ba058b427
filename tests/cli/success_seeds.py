#!/usr/bin/env python3
"""bench success holds on any seed (issue 19 §5): three seeds of 30 trials each, every two seeds'
95 % Wilson intervals overlapping, and on no seed an infeasible scene reported a success (per
class). Usage: success_seeds.py [--trials N] DECANT OUTDIR [SEED ...] (N: 30 by default; the
sanitizer build passes fewer, since it checks the code path for memory errors, not the statistics).

Issue 19 §5 asks for each seed's rate inside the others' intervals. At 27 feasible scenes a seed
and a rate near 0.5 (where bench success stands today), two draws of one and the same distribution
miss that by chance about one time in five per pair, nearly one in two for three seeds: a test that
fails on its own. Two intervals that do not even overlap happen by chance about once in a hundred
per pair, so that is the check; the stricter one is printed beside it. That rate holds at 27
feasible scenes; with fewer (the sanitizer build's 10 trials, 9 feasible) two draws of one
distribution miss it far more often (1/9 against 7/9 at a rate near 0.45), so below
MIN_FEASIBLE_FOR_INTERVALS the overlap is printed, not checked: such a run checks the code path and
that no infeasible scene reports a success."""

MIN_FEASIBLE_FOR_INTERVALS = 27

import json
import os
import subprocess
import sys


def main() -> int:
    args = sys.argv[1:]
    trials = 30
    if args[:1] == ["--trials"]:
        trials, args = int(args[1]), args[2:]
    decant, out_dir = args[0], args[1]
    seeds = [int(s) for s in args[2:]] or [1, 2, 3]
    os.makedirs(out_dir, exist_ok=True)
    runs = {}
    for seed in seeds:
        path = os.path.join(out_dir, f"bench_success_seed{seed}.json")
        subprocess.run([decant, "bench", "success", "--trials", str(trials), "--episodes", "1", "--seed", str(seed),
                        "--json", path], check=True, stdout=subprocess.DEVNULL)
        with open(path) as f:
            runs[seed] = json.load(f)
    failures = []
    for seed, run in runs.items():
        print(f"seed {seed}: success rate {run['success_rate']:.3f}, 95 % interval "
              f"[{run['success_rate_ci95'][0]:.3f}, {run['success_rate_ci95'][1]:.3f}]")
        for name, row in run["infeasible_by_class"].items():
            if row["reported_success"]:
                failures.append(f"seed {seed}: {row['reported_success']} infeasible '{name}' scene(s) reported a success")
        for other, other_run in runs.items():
            if other == seed:
                continue
            low, high = other_run["success_rate_ci95"]
            own_low, own_high = run["success_rate_ci95"]
            if not low <= run["success_rate"] <= high:
                print(f"  (seed {seed}'s rate {run['success_rate']:.3f} lies outside seed {other}'s interval "
                      f"[{low:.3f}, {high:.3f}])")
            if other > seed and (own_high < low or high < own_low):
                message = (f"seeds {seed} and {other}: their intervals [{own_low:.3f}, {own_high:.3f}] and "
                           f"[{low:.3f}, {high:.3f}] do not overlap")
                feasible = min(run["trials"] - run["infeasible"], other_run["trials"] - other_run["infeasible"])
                if feasible >= MIN_FEASIBLE_FOR_INTERVALS:
                    failures.append(message)
                else:
                    print(f"  ({message}; {feasible} feasible scenes are too few for the check)")
        if sum(row["scenes"] for row in run["infeasible_by_class"].values()) != run["infeasible"]:
            failures.append(f"seed {seed}: the infeasible classes do not add up to the infeasible scenes")
    for f in failures:
        print(f)
    print("success_seeds: ok" if not failures else f"success_seeds: {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
