#!/usr/bin/env python3
"""Judges each demo run by what the paper's experiment shows and prints the summary table.

usage: demo_table.py OUT_DIR SCENARIO...   (exit 0 when every scenario passes)
The same expectations are asserted by the experiment ctests (test/integration/experiments).
"""
import json
import os
import sys


def robots(m):
    return m["robots"].values()


def clean(m):
    """Every robot arrived, nothing touched, AMCL within 10 cm."""
    problems = []
    if not m["completed"] or m["deadlock"]:
        problems.append("not completed" + (" (deadlock)" if m["deadlock"] else ""))
    if m["collisions"] != 0:
        problems.append(f"{m['collisions']} collisions")
    for rid, r in m["robots"].items():
        if r["loc_rmse_m"] >= 0.1:
            problems.append(f"{rid} loc_rmse {r['loc_rmse_m']:.3f} m")
    return problems


def entries(m, region, expected):
    reg = m["regions"].get(region, {})
    problems = []
    if reg.get("max_occupancy") != 1:
        problems.append(f"max_occupancy {reg.get('max_occupancy')}")
    if reg.get("entries") != expected:
        problems.append(f"entries {reg.get('entries')}")
    return problems


CHECKS = {
    "prohibition_desk": lambda m: clean(m) + [
        f"prohibited {r['prohibited_s']:.1f} s" for r in robots(m) if r["prohibited_s"] > 0],
    "prohibition_desk_nofilter": lambda m: [] if any(
        r["prohibited_s"] > 0 for r in robots(m)) else ["expected the path under the desk"],
    "lane_boxes": lambda m: clean(m) + [
        f"lane violation {r['lane_violation_s']:.1f} s" for r in robots(m)
        if r["lane_violation_s"] > 0],
    "fleet_swap": lambda m: clean(m) + (
        [] if m["min_separation_m"] >= 0.1 else [f"separation {m['min_separation_m']:.2f} m"]),
    "fleet_swap_lidar_only": lambda m: [],  # reported beside fleet_swap
    "narrow_path": lambda m: clean(m) + entries(m, "narrow", ["amr_b", "amr_a"]),
    "exclusive_area": lambda m: clean(m) + entries(m, "work_area", ["amr_b", "amr_a"]),
}


def key_metrics(m):
    parts = [f"collisions {m['collisions']}", f"min sep {m['min_separation_m']:.2f} m"]
    for rid, r in m["robots"].items():
        bits = [f"{r['time_s']:.0f} s" if r["reached"] else "not reached"]
        if r["prohibited_s"] > 0:
            bits.append(f"prohibited {r['prohibited_s']:.1f} s")
        if r["lane_violation_s"] > 0:
            bits.append(f"lane viol {r['lane_violation_s']:.1f} s")
        if r["wait_s"] >= 1.0:
            bits.append(f"wait {r['wait_s']:.0f} s")
        bits.append(f"rmse {r['loc_rmse_m'] * 100:.1f} cm")
        parts.append(f"{rid}: " + ", ".join(bits))
    for rid, reg in m["regions"].items():
        parts.append(f"{rid}: occupancy {reg['max_occupancy']}, entries {','.join(reg['entries'])}")
    return "; ".join(parts)


def main():
    out, scenarios = sys.argv[1], sys.argv[2:]
    rows, all_ok = [], True
    for s in scenarios:
        try:
            with open(os.path.join(out, s, "metrics.json")) as f:
                dds = json.load(f)
            with open(os.path.join(out, s, "lockstep", "metrics.json")) as f:
                lock = json.load(f)
        except (OSError, ValueError) as e:
            rows.append((s, "FAIL", f"no metrics: {e}", "-", "-", "-"))
            all_ok = False
            continue
        problems = CHECKS[s](dds) + [f"lockstep: {p}" for p in CHECKS[s](lock)]
        ok = not problems
        all_ok = all_ok and ok
        rows.append((s, "pass" if ok else "FAIL", key_metrics(dds) +
                     ("" if ok else "  <- " + "; ".join(problems)),
                     f"{lock['wall_time_s']:.1f} s", f"{dds['wall_time_s']:.1f} s",
                     os.path.join(out, s, "final.png")))
    head = ("scenario", "result", "lockstep wall", "DDS wall", "pictures")
    cols = [(r[0], r[1], r[3], r[4], r[5]) for r in rows]
    widths = [max(len(str(c[i])) for c in cols + [head]) for i in range(len(head))]
    print()
    print(" | ".join(h.ljust(w) for h, w in zip(head, widths)))
    print("-+-".join("-" * w for w in widths))
    for r, c in zip(rows, cols):
        print(" | ".join(str(v).ljust(w) for v, w in zip(c, widths)))
        print("    " + r[2])
    print()
    print("demo: all experiments pass" if all_ok else "demo: some experiments FAILED")
    return 0 if all_ok else 1


if __name__ == "__main__":
    sys.exit(main())
