"""How complete coopdmp.equilibria's default search is: 36 seeded random problems in the plane,
N = 2-5 agents on complete graphs, the default search against Newton in positions from 50000
starts (the old default took 64), and the search's own completeness estimate.

    python benches/equilibria_completeness.py [--brute 50000]

Prints one line per problem and the totals; the table in benches/RESULTS.md comes from it.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import coopdmp


def problem(seed: int):
    rng = np.random.default_rng(seed)
    n = 2 + seed % 4
    edges = [(i, j, float(rng.uniform(0.2, 1.2)), 1.0) for i in range(n) for j in range(i + 1, n)]
    return coopdmp.Formation.from_edges(n, 2, edges), rng.uniform(-0.5, 0.5, (n, 2))


def union(lists, tol=1e-6):
    out = []
    for e in (e for lst in lists for e in lst):
        if not any(np.abs(e["position"] - o["position"]).max() < tol for o in out):
            out.append(e)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--brute", type=int, default=50000, help="position starts of the brute force")
    ap.add_argument("--problems", type=int, default=36)
    args = ap.parse_args()
    totals = {"search": 0, "old": 0, "brute": 0, "union": 0}
    t_search = t_brute = 0.0
    print(f"{'seed':>4} {'N':>2} {'search':>6} {'est.':>6} {'old 64':>6} {'brute':>6} {'union':>6}")
    for seed in range(args.problems):
        f, g = problem(seed)
        t0 = time.perf_counter()
        rep = coopdmp.equilibrium_search(f, g)
        t_search += time.perf_counter() - t0
        old = coopdmp.equilibria(f, g, n_starts=64)
        t0 = time.perf_counter()
        brute = coopdmp.equilibria(f, g, n_starts=args.brute, seed=seed + 1, margin=1.0)
        t_brute += time.perf_counter() - t0
        every = union([rep["equilibria"], brute, old])
        row = (len(rep["equilibria"]), len(old), len(brute), len(every))
        for k, v in zip(("search", "old", "brute", "union"), row):
            totals[k] += v
        print(f"{seed:>4} {f.n_agents:>2} {row[0]:>6} {rep['estimated_total']:>6.1f} {row[1]:>6} "
              f"{row[2]:>6} {row[3]:>6}")
    print(f"totals: search {totals['search']}, old default {totals['old']}, brute force "
          f"{totals['brute']}, union {totals['union']}; search {t_search:.2f} s, brute force "
          f"{t_brute:.2f} s")


if __name__ == "__main__":
    main()
