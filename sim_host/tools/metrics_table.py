#!/usr/bin/python3
"""Markdown table of the metrics.json files of several runs (for docs/scenarios.md).

usage: metrics_table.py RUN_DIR...   (each RUN_DIR holds a metrics.json)
"""
import json
import os
import sys

COLS = [("collided", "coll."), ("min_clearance_m", "min clear. m"), ("max_abs_xte_m", "max xte m"),
        ("rms_xte_m", "rms xte m"), ("final_xte_m", "final xte m"), ("goal_reached", "goal"),
        ("time_to_goal_s", "t goal s"), ("rudder_saturation_fraction", "sat."),
        ("max_abs_rudder_deg", "max rud. deg"), ("rudder_reversals_per_min", "rev./min"),
        ("qp_iterations_max", "QP it. max"), ("qp_fallbacks", "fallb."),
        ("failsafe_entries", "failsafe"), ("alarm_flags_seen", "alarms")]


def fmt(v):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.2f}"
    if isinstance(v, list):
        return ", ".join(v) if v else "-"
    return str(v)


def main(dirs):
    print("| scenario | " + " | ".join(c[1] for c in COLS) + " |")
    print("|---" * (len(COLS) + 1) + "|")
    for d in dirs:
        p = os.path.join(d, "metrics.json")
        if not os.path.exists(p):
            continue
        m = json.load(open(p))
        print(f"| {m['scenario']} | " + " | ".join(fmt(m.get(k)) for k, _ in COLS) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
