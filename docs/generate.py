"""Renders the documents whose numbers come from runs, so that no number is typed by hand.

``docs/reproduce.md`` is rendered from ``docs/reproduce.md.in`` and the ``metrics.json`` files of
``coopdmp reproduce`` (point masses) and ``coopdmp reproduce --robot lwr`` (arms), kept in
``docs/metrics/point.json`` and ``docs/metrics/lwr.json``. Placeholders in the template:

- ``{{fig6.planned.peak_reduction_pct:.1f}}``: a metric of the point-mass run (the experiment,
  then the path into its ``metrics``), formatted with a Python format spec;
  ``{{fig4.on.other_manipulator_response_m*1e3:.1f}}`` scales it first (here m to mm);
- ``{{lwr:fig6.planned.peak_reduction_pct:.1f}}``: the same from the arms' run;
- ``{{table:fig6}}`` and ``{{table:lwr:fig6}}``: the experiment's table as ``coopdmp reproduce``
  prints it;
- ``{{compare}}``: the point-mass / arm comparison table;
- ``{{run:lwr.wall_s:.1f}}``: a top-level field of a run's ``metrics.json``.

Usage::

    python docs/generate.py                    # rewrite docs/reproduce.md from the kept metrics
    python docs/generate.py --check            # exit 1 if docs/reproduce.md is not current
    python docs/generate.py --point OUT/metrics.json --lwr OUT/lwr/metrics.json --check-metrics
                                               # exit 1 if a fresh run's numbers differ from the
                                               # kept ones by more than RTOL (what .ci/run does)
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
TEMPLATE = DOCS / "reproduce.md.in"
OUTPUT = DOCS / "reproduce.md"
KEPT = {"point": DOCS / "metrics" / "point.json", "lwr": DOCS / "metrics" / "lwr.json"}
PLACEHOLDER = re.compile(r"\{\{(.*?)\}\}")
#: Keys that measure the machine, not the physics: not compared between runs.
TIMING_KEYS = {"wall_s"}
#: Relative tolerance of ``--check-metrics``. A run is bit for bit the same on one machine, but
#: glibc picks its ``exp``/``sin``/``cos`` by CPU (FMA or not), so two machines differ in the last
#: bits (seen: 1e-14 relative in Fig. 4, 1e-8 after Fig. 6's six ILC repetitions). The report
#: prints at most four significant digits; a real change moves a number by far more.
RTOL = 1e-6


def table(summary: dict) -> str:
    """The Markdown table of one experiment, as ``coopdmp reproduce`` prints it."""
    header, rows = summary["table"]["columns"], summary["table"]["rows"]
    every = [header] + rows
    widths = [max(len(str(r[i])) for r in every) for i in range(len(header))]
    line = lambda r: "| " + " | ".join(str(c).ljust(w) for c, w in zip(r, widths)) + " |"  # noqa: E731
    out = [f"{summary['title']}", "", line(header), "|" + "|".join("-" * (w + 2) for w in widths) + "|"]
    out += [line(r) for r in rows]
    return "\n".join(out)


def lookup(metrics: dict, path: str):
    name, _, rest = path.partition(".")
    value = metrics["experiments"][name]["metrics"]
    for key in rest.split("."):
        value = value[int(key)] if isinstance(value, list) else value[key]
    return value


def compare(runs: dict) -> str:
    """Point masses and arms side by side, from the two runs' metrics."""
    p, a = runs["point"], runs["lwr"]

    def both(fmt):
        return fmt(p), fmt(a)

    def mm(m, path):
        return lookup(m, path) * 1e3

    rows = [
        ("Fig. 4: peak formation error during the push, off -> on (mm)",
         *both(lambda m: f"{mm(m, 'fig4.off.max_error_during_push_m'):.2f} -> {mm(m, 'fig4.on.max_error_during_push_m'):.2f}")),
        ("Fig. 4: manipulator 1 follows the push on 2, off / on (mm)",
         *both(lambda m: f"{mm(m, 'fig4.off.other_manipulator_response_m'):.2f} / {mm(m, 'fig4.on.other_manipulator_response_m'):.2f}")),
        ("Fig. 5: phase difference when cooperation returns (rad)",
         *both(lambda m: f"{lookup(m, 'fig5.sync.phase_difference_when_cooperation_returns_rad'):.3f}")),
        ("Fig. 5: time to resynchronise under 0.05 rad (s)",
         *both(lambda m: f"{lookup(m, 'fig5.sync.resync_time_s'):.1f}")),
        ("Fig. 5: final phase difference, sync / paper only (rad)",
         *both(lambda m: f"{lookup(m, 'fig5.sync.final_phase_difference_rad'):.3f} / {lookup(m, 'fig5.paper.final_phase_difference_rad'):.3f}")),
        ("Fig. 6: peak internal force, off -> planned coupling (N)",
         *both(lambda m: f"{lookup(m, 'fig6.off.peak_internal_force_N'):.2f} -> {lookup(m, 'fig6.planned.peak_internal_force_N'):.3f} (-{lookup(m, 'fig6.planned.peak_reduction_pct'):.1f} %)")),
        ("Fig. 6: RMS internal force, off -> planned coupling (N)",
         *both(lambda m: f"{lookup(m, 'fig6.off.rms_internal_force_N'):.2f} -> {lookup(m, 'fig6.planned.rms_internal_force_N'):.3f} (-{lookup(m, 'fig6.planned.rms_reduction_pct'):.1f} %)")),
        ("Fig. 6: peak internal force, measured coupling (N)",
         *both(lambda m: f"{lookup(m, 'fig6.measured.peak_internal_force_N'):.2f} (-{lookup(m, 'fig6.measured.peak_reduction_pct'):.1f} %)")),
        ("Fig. 6: peak internal force, measured coupling + force term (N)",
         *both(lambda m: f"{lookup(m, 'fig6.force.peak_internal_force_N'):.3f} (-{lookup(m, 'fig6.force.peak_reduction_pct'):.1f} %)")),
        ("Fig. 6: peak internal force, force term + ILC, last repetition (N)",
         *both(lambda m: f"{lookup(m, 'fig6.ilc.peak_internal_force_N'):.3f} (-{lookup(m, 'fig6.ilc.peak_reduction_pct'):.1f} %)")),
        ("plate3: peak tension, off -> measured coupling + force term (N)",
         *both(lambda m: f"{lookup(m, 'plate3.off.peak_internal_force_N'):.2f} -> {lookup(m, 'plate3.force.peak_internal_force_N'):.3f} (-{lookup(m, 'plate3.force.peak_reduction_pct'):.1f} %)")),
        ("plate3: peak tension, force term + ILC, last repetition (N)",
         *both(lambda m: f"{lookup(m, 'plate3.ilc.peak_internal_force_N'):.3f} (-{lookup(m, 'plate3.ilc.peak_reduction_pct'):.1f} %)")),
        ("rigid: peak internal force, off -> pose coupling (N)",
         *both(lambda m: f"{lookup(m, 'rigid.off.peak_internal_force_N'):.2f} -> {lookup(m, 'rigid.pose.peak_internal_force_N'):.3f} (-{lookup(m, 'rigid.pose.force_reduction_pct'):.1f} %)")),
        ("rigid: peak internal moment, off -> pose coupling (N m)",
         *both(lambda m: f"{lookup(m, 'rigid.off.peak_internal_moment_Nm'):.3f} -> {lookup(m, 'rigid.pose.peak_internal_moment_Nm'):.4f} (-{lookup(m, 'rigid.pose.moment_reduction_pct'):.1f} %)")),
    ]
    names = ("fig4", "fig5", "fig6", "plate3", "rigid")
    arms = [a["experiments"][f]["metrics"]["arms"] for f in names]
    rows += [
        ("closest approach to a joint limit (deg): Figs. 4, 5, 6, plate3, rigid", "-",
         ", ".join(f"{x['min_joint_limit_margin_deg']:.1f}" for x in arms)),
        ("least elbow bend (deg): Figs. 4, 5, 6, plate3, rigid", "-",
         ", ".join(f"{x['min_elbow_bend_deg']:.1f}" for x in arms)),
    ]
    header = ("quantity", "point masses", "LWR arms")
    every = [header] + rows
    widths = [max(len(r[i]) for r in every) for i in range(3)]
    line = lambda r: "| " + " | ".join(c.ljust(w) for c, w in zip(r, widths)) + " |"  # noqa: E731
    return "\n".join([line(header), "|" + "|".join("-" * (w + 2) for w in widths) + "|"] + [line(r) for r in rows])


def render(runs: dict, template: str) -> str:
    def fill(match: re.Match) -> str:
        spec = match.group(1).strip()
        if spec == "compare":
            return compare(runs)
        if spec.startswith("table:"):
            rest = spec[len("table:"):]
            robot, _, name = rest.rpartition(":")
            return table(runs[robot or "point"]["experiments"][name])
        if spec.startswith("run:"):
            robot, _, rest = spec[len("run:"):].partition(".")
            key, _, fmt = rest.partition(":")
            return format(runs[robot][key], fmt)
        robot = "point"
        if spec.startswith("lwr:"):
            robot, spec = "lwr", spec[4:]
        path, _, fmt = spec.partition(":")
        factor = 1.0
        if "*" in path:
            path, scale = path.split("*")
            factor = float(scale)
        value = lookup(runs[robot], path)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            value = value * factor if factor != 1.0 else value
        return format(value, fmt)

    header = ("<!-- Generated by docs/generate.py from docs/reproduce.md.in and docs/metrics/*.json: "
              "edit those, not this file. -->\n")
    return header + PLACEHOLDER.sub(fill, template)


def physics(metrics: dict) -> dict:
    """The metrics without the machine's timings."""
    if isinstance(metrics, dict):
        return {k: physics(v) for k, v in metrics.items() if k not in TIMING_KEYS}
    if isinstance(metrics, list):
        return [physics(v) for v in metrics]
    return metrics


def differences(kept, fresh, path: str = "") -> list[str]:
    """Where two metrics trees differ: structure or strings exactly, numbers beyond ``RTOL``."""
    if isinstance(kept, dict) and isinstance(fresh, dict):
        if set(kept) != set(fresh):
            return [f"{path or '.'}: keys {sorted(set(kept) ^ set(fresh))}"]
        return [d for k in kept for d in differences(kept[k], fresh[k], f"{path}.{k}")]
    if isinstance(kept, list) and isinstance(fresh, list):
        if len(kept) != len(fresh):
            return [f"{path}: {len(kept)} vs {len(fresh)} items"]
        return [d for i, (a, b) in enumerate(zip(kept, fresh)) for d in differences(a, b, f"{path}[{i}]")]
    numbers = (int, float)
    if (isinstance(kept, numbers) and isinstance(fresh, numbers)
            and not isinstance(kept, bool) and not isinstance(fresh, bool)):
        if abs(kept - fresh) <= RTOL * max(abs(kept), abs(fresh)) or kept == fresh:
            return []
    elif kept == fresh:
        return []
    return [f"{path}: {kept!r} vs {fresh!r}"]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if docs/reproduce.md is stale")
    parser.add_argument("--point", type=Path, default=KEPT["point"], help="metrics.json of the point-mass run")
    parser.add_argument("--lwr", type=Path, default=KEPT["lwr"], help="metrics.json of the --robot lwr run")
    parser.add_argument("--check-metrics", action="store_true",
                        help="exit 1 if --point/--lwr differ from the kept docs/metrics/*.json")
    parser.add_argument("--keep", action="store_true", help="copy --point/--lwr into docs/metrics/")
    args = parser.parse_args(argv)
    runs = {"point": json.loads(args.point.read_text()), "lwr": json.loads(args.lwr.read_text())}
    if args.check_metrics:
        stale = []
        for robot, path in KEPT.items():
            found = differences(physics(json.loads(path.read_text())), physics(runs[robot]))
            if found:
                stale.append(robot)
                print(f"{robot}: " + "; ".join(found[:5]), file=sys.stderr)
        if stale:
            print(f"docs/metrics/{', '.join(stale)}.json: the fresh run's numbers differ; rerun "
                  f"coopdmp reproduce and python docs/generate.py --keep", file=sys.stderr)
            return 1
        print("docs/metrics: the fresh runs give the kept numbers")
        return 0
    if args.keep:
        for robot, path in KEPT.items():
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(runs[robot], indent=2) + "\n")
    text = render(runs, TEMPLATE.read_text())
    if args.check:
        if not OUTPUT.exists() or OUTPUT.read_text() != text:
            print("docs/reproduce.md is stale: run python docs/generate.py", file=sys.stderr)
            return 1
        print("docs/reproduce.md is current")
        return 0
    OUTPUT.write_text(text)
    print(f"wrote {OUTPUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
