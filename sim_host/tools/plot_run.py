#!/usr/bin/python3
"""Plot one usv-sim run in the manner of the paper's figures 8-10.

usage: plot_run.py OUTDIR SCENARIO.toml [--out FILE.png]

Left: the route, the vessel's path, each obstacle (filled, radius a) and its influence
circle (radius a + d0, d0 = lambda0 * a, where the repulsion acts); each [[traffic]]
vessel's track (dotted), its hull where the vessel came closest to it and the line of that
closest approach. Right, over time:
yaw rate, heading error, cross-track error, rudder (command and actual).
"""
import csv
import math
import os
import sys
import tempfile

try:
    import tomllib
except ImportError:  # Python < 3.11
    tomllib = None

# A writable cache even when HOME is read-only (the vcan-run QEMU guest).
os.environ.setdefault("MPLCONFIGDIR", os.path.join(tempfile.gettempdir(), "usv-sim-matplotlib"))
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def traffic_at(v, t):
    """Hull centre and course (rad) of a [[traffic]] vessel at t, as sim_host moves it."""
    x, y = v["x_m"], v["y_m"]
    c, spd, t0 = math.radians(v["course_deg"]), v["speed_mps"], 0.0
    for lt, lc, ls in v.get("legs", []):
        if lt > t:
            break
        x += spd * math.sin(c) * (lt - t0)
        y += spd * math.cos(c) * (lt - t0)
        c, spd, t0 = math.radians(lc), ls, lt
    return x + spd * math.sin(c) * (t - t0), y + spd * math.cos(c) * (t - t0), c


def draw_traffic(ax, sc, rows):
    for i, v in enumerate(sc.get("traffic", [])):
        track = [traffic_at(v, float(r["t_s"])) for r in rows]
        ax.plot([p[0] for p in track], [p[1] for p in track], "m:", lw=1,
                label="traffic" if i == 0 else None)
        k = min(range(len(rows)), key=lambda j: math.hypot(float(rows[j]["x_m"]) - track[j][0],
                                                           float(rows[j]["y_m"]) - track[j][1]))
        x, y, c = track[k]
        ux, uy = float(rows[k]["x_m"]), float(rows[k]["y_m"])
        hl, hb = 0.5 * v["length_m"], 0.5 * v["beam_m"]
        # The hull box along the course (x east, y north; compass course c).
        corners = [(a * hl, b * hb) for a, b in ((1, 1), (1, -1), (-1, -1), (-1, 1), (1, 1))]
        ax.plot([x + al * math.sin(c) + ac * math.cos(c) for al, ac in corners],
                [y + al * math.cos(c) - ac * math.sin(c) for al, ac in corners], "m-", lw=1)
        ax.plot([ux, x], [uy, y], "m-", lw=0.6)
        ax.annotate(f"{v.get('name') or v['mmsi']}: CPA {math.hypot(ux - x, uy - y):.1f} m, "
                    f"t={float(rows[k]['t_s']):.1f} s", (x, y), fontsize=7, color="m")


def main(argv):
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    out_dir, scenario = argv[1], argv[2]
    png = argv[4] if len(argv) >= 5 and argv[3] == "--out" else out_dir + "/plot.png"
    with open(scenario, "rb") as f:
        sc = tomllib.load(f) if tomllib else {}
    rows = []
    with open(out_dir + "/trajectory.csv", newline="") as f:
        for r in csv.DictReader(f):
            rows.append(r)
    t = [float(r["t_s"]) for r in rows]
    col = lambda k: [float(r[k]) for r in rows]  # noqa: E731

    fig = plt.figure(figsize=(13, 7.5))
    gs = fig.add_gridspec(4, 2, width_ratios=[1.15, 1.0])
    ax = fig.add_subplot(gs[:, 0])
    wps = sc.get("route", {}).get("waypoints_m", [])
    if wps:
        ax.plot([w[0] for w in wps], [w[1] for w in wps], "k--", lw=1, label="route")
    ax.plot(col("x_m"), col("y_m"), "b-", lw=1.5, label="vessel")
    ax.plot(rows[0] and float(rows[0]["x_m"]), float(rows[0]["y_m"]), "go", label="start")
    for i, o in enumerate(sc.get("obstacle", [])):
        a = 0.5 * o["diameter_m"]
        d0 = o["safety_factor"] * a
        vx, vy = o.get("vx_mps", 0.0), o.get("vy_mps", 0.0)
        moving = vx != 0.0 or vy != 0.0
        # A moving obstacle is drawn where it was when the vessel was closest to it.
        tc = 0.0
        if moving:
            best = math.inf
            for r in rows:
                tt = float(r["t_s"])
                d = math.hypot(float(r["x_m"]) - (o["x_m"] + vx * tt), float(r["y_m"]) - (o["y_m"] + vy * tt))
                if d < best:
                    best, tc = d, tt
            ax.plot([o["x_m"], o["x_m"] + vx * t[-1]], [o["y_m"], o["y_m"] + vy * t[-1]], "r:", lw=1)
        cx, cy = o["x_m"] + vx * tc, o["y_m"] + vy * tc
        ax.add_patch(plt.Circle((cx, cy), a, color="r", alpha=0.6,
                                label="obstacle" if i == 0 else None))
        ax.add_patch(plt.Circle((cx, cy), a + d0, color="r", fill=False, ls="--", lw=0.8,
                                label="influence (a + d0)" if i == 0 else None))
        if moving:
            ax.annotate(f"t={tc:.1f} s", (cx, cy), fontsize=8)
    draw_traffic(ax, sc, rows)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)")
    ax.set_title(sc.get("name", out_dir))
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize=8)

    panels = [("yaw_rate_dps", "yaw rate (deg/s)"), ("heading_error_deg", "heading error (deg)"),
              ("xte_m", "cross-track error (m)"), (None, "rudder (deg)")]
    for k, (key, label) in enumerate(panels):
        a2 = fig.add_subplot(gs[k, 1])
        if key:
            a2.plot(t, col(key), "b-", lw=1)
        else:
            a2.plot(t, col("rudder_cmd_deg"), "c-", lw=0.8, label="command")
            a2.plot(t, col("rudder_deg"), "b-", lw=1, label="actual")
            a2.legend(loc="best", fontsize=8)
            a2.set_xlabel("t (s)")
        a2.set_ylabel(label, fontsize=9)
        a2.grid(True, lw=0.3)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    print(png)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
