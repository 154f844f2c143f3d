#!/usr/bin/python3
"""Fig:ComparisonVolume and Fig:ComparisonVolumeVelocities from the files of
scripts/paper/comparison_volume.sh:
  plot_comparison_volume.py OUT_DIR
reads OUT_DIR/reference.h5, reference-fast.h5, {nominal,fast}-{tracking,volume}.h5,
nominal-compatibility-{1,2}.h5 (manip-track) and compare.json (manip-compare); writes comparison_volume.png,
comparison_volume_velocities.png, results.json and table.md.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rest_plots as rp  # noqa: E402
from rest_plots import mp, tp  # noqa: E402
import matplotlib.colors as mcolors  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SCALE = 0.05  # ellipses p + 0.05 M^(1/2) u, |u| = 1
CONTROLLERS = {"tracking": ("ellipsoid tracking", rp.PURPLE), "volume": ("volume maximisation", rp.YELLOW),
               "compatibility": ("compatibility-index maximisation", rp.LIGHT_BLUE)}
SNAPSHOTS = 6
MOVING = 0.1  # samples with a desired speed above this fraction of its peak count as "moving"


def joined(runs):
    """One run from consecutive runs that share their boundary sample (the legs of the compatibility arm)."""
    out = {k: np.concatenate([runs[0][k]] + [r[k][1:] for r in runs[1:]]) for k in ("t", "q", "x", "M")}
    out["diagnostics"] = {k: np.concatenate([runs[0]["diagnostics"][k]] +
                                            [r["diagnostics"][k][1:] for r in runs[1:]])
                          for k in ("distance", "position_error")}
    out["attrs"] = runs[0]["attrs"]
    return out


def desired_velocity(reference):
    """The feed-forward velocity manip-track derives from x: forward differences, 0 for the last sample."""
    v = np.zeros_like(reference["x"])
    v[:-1] = np.diff(reference["x"], axis=0) / np.diff(reference["t"])[:, None]
    return v


def achieved_velocity(run):
    """x_dot reaching each sample (backward differences; 0 for the first), m/s."""
    v = np.zeros_like(run["x"])
    v[1:] = np.diff(run["x"], axis=0) / np.diff(run["t"])[:, None]
    return v


def misalignment(run, reference):
    """Angle (deg) between the major axis of M_t and the desired direction of motion, over moving samples."""
    v = desired_velocity(reference)
    speed = np.linalg.norm(v, axis=1)
    angles = []
    for i in np.flatnonzero(speed > MOVING * speed.max()):
        w, e = np.linalg.eigh(run["M"][i])
        c = abs(np.dot(e[:, 1], v[i] / speed[i]))
        angles.append(np.degrees(np.arccos(min(1.0, c))))
    return np.array(angles)


def compatibility(run, reference):
    """(u^T M^-1 u)^(-1/2) along the desired direction of motion u, over moving samples (m/s per rad/s)."""
    v = desired_velocity(reference)
    speed = np.linalg.norm(v, axis=1)
    moving = np.flatnonzero(speed > MOVING * speed.max())
    return np.array([1.0 / np.sqrt(v[i] @ np.linalg.solve(run["M"][i], v[i]) / speed[i] ** 2) for i in moving])


def shades(color, n):
    """n shades of color, light to dark (the paper: robot colours darken as the movement evolves)."""
    c = np.array(mcolors.to_rgb(color))
    return [tuple(1 - (1 - c) * f) for f in np.linspace(0.35, 1.0, n)]


def postures(ax, reference, runs, names):
    ax.plot(reference["x"][:, 0], reference["x"][:, 1], "k--", lw=1, label="desired path")
    idx = np.linspace(0, len(reference["t"]) - 1, SNAPSHOTS).astype(int)
    for name in names:
        run = runs[name]
        label, color = CONTROLLERS[name]
        links = tp.links_of(run)
        for k, (i, c) in enumerate(zip(idx, shades(color, SNAPSHOTS))):
            x = mp.draw_posture(ax, links, run["q"][i], c, label=label if k == len(idx) - 1 else None, alpha=0.9)
            mp.draw_ellipse(ax, x, run["M"][i], SCALE, color, alpha=0.3)
    for k, i in enumerate(idx):
        mp.draw_ellipse(ax, reference["x"][i], reference["M"][i], SCALE, rp.GREEN, alpha=1.0, fill=False,
                        lw=1.5, label="desired $\\hat M$" if k == 0 else None)
    return idx


def main(out):
    ref = {s: mp.read_runs(os.path.join(out, "reference%s.h5" % ("" if s == "nominal" else "-fast")))[0]
           for s in ("nominal", "fast")}
    runs = {s: {c: mp.read_runs(os.path.join(out, "%s-%s.h5" % (s, c)))[0] for c in ("tracking", "volume")}
            for s in ("nominal", "fast")}
    runs["nominal"]["compatibility"] = joined([mp.read_runs(os.path.join(out, "nominal-compatibility-%d.h5" % k))[0]
                                              for k in (1, 2)])
    table = tp.read_table(os.path.join(out, "compare.json"))

    fig = plt.figure(figsize=(15, 9))
    grid = fig.add_gridspec(2, SNAPSHOTS, height_ratios=[3, 1])
    ax = fig.add_subplot(grid[0, :SNAPSHOTS // 2])
    idx = postures(ax, ref["nominal"], runs["nominal"], ["tracking", "volume"])
    mp.finish(ax, "(a) ellipsoid tracking vs volume maximisation")
    ax = fig.add_subplot(grid[0, SNAPSHOTS // 2:])
    postures(ax, ref["nominal"], runs["nominal"], ["tracking", "compatibility"])
    mp.finish(ax, "(c) ellipsoid tracking vs compatibility-index maximisation")
    for k, i in enumerate(idx):
        ax = fig.add_subplot(grid[1, k])
        mp.draw_ellipse(ax, [0, 0], ref["nominal"]["M"][i], 1.0, rp.GREEN, alpha=1.0, fill=False, lw=2,
                        label="desired")
        for name in ("tracking", "volume"):
            label, color = CONTROLLERS[name]
            mp.draw_ellipse(ax, [0, 0], runs["nominal"][name]["M"][i], 1.0, color, alpha=0.4, label=label)
        shown = [ref["nominal"]["M"][i]] + [runs["nominal"][n]["M"][i] for n in ("tracking", "volume")]
        lim = 1.1 * np.sqrt(max(np.linalg.eigvalsh(m).max() for m in shown))
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_aspect("equal")
        ax.set_title("(b) t = %.2g s" % ref["nominal"]["t"][i], fontsize=9)
        ax.set_xlabel("$\\dot x_1$ [m/s]", fontsize=8)
        ax.set_ylabel("$\\dot x_2$ [m/s]", fontsize=8)
        ax.tick_params(labelsize=7)
    ax.legend(fontsize=6)
    fig.suptitle("Fig. ComparisonVolume: 8-DoF planar arms (links 1 m) on an L-shaped path; ellipses "
                 "%.2g $M^{1/2}u$ (close-ups: $M^{1/2}u$ for $|\\dot q| = 1$ rad/s)" % SCALE)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "comparison_volume.png"), dpi=120)

    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex="col")
    for col, speed in enumerate(("nominal", "fast")):
        v_hat = desired_velocity(ref[speed])
        for row in range(2):
            ax = axes[row, col]
            ax.plot(ref[speed]["t"], v_hat[:, row], color=rp.GREEN, lw=3, label="desired")
            for name in ("tracking", "volume"):
                label, color = CONTROLLERS[name]
                r = runs[speed][name]
                ax.plot(r["t"], achieved_velocity(r)[:, row], color=color, lw=1.5, label=label)
            ax.set_ylabel("$\\dot x_%d$ [m/s]" % (row + 1))
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
        axes[0, col].set_title("%s profile, $K_x$ = %s /s" % (speed, tp.option(runs[speed]["tracking"], "gain-x")))
        axes[1, col].set_xlabel("t [s]")
    fig.suptitle("Fig. ComparisonVolumeVelocities: achieved Cartesian velocities (same gains for both arms)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "comparison_volume_velocities.png"), dpi=120)

    labels = {("nominal", "compatibility"): ["nominal-compatibility-1", "nominal-compatibility-2"]}
    rows, summary = [], {}
    for speed in ("nominal", "fast"):
        for name, run in runs[speed].items():
            keys = labels.get((speed, name), ["%s-%s" % (speed, name)])
            angle = misalignment(run, ref[speed])
            v_err = np.linalg.norm(achieved_velocity(run)[1:] - desired_velocity(ref[speed])[:-1], axis=1)
            s = summary[speed, name] = {
                "mean d": float(run["diagnostics"]["distance"].mean()),
                "max position error": max(table[k]["max_position_error"] for k in keys),
                "mean misalignment": float(angle.mean()),
                "perpendicular": float((angle > 45.0).mean()),
                "min compatibility": float(compatibility(run, ref[speed]).min()),
                "max velocity error": float(v_err.max()),
                "max step change": max(table[k]["max_step_change"] for k in keys)}
            prefix = "%s profile, %s: " % (speed, CONTROLLERS[name][0])
            rows += [[prefix + "mean d(M_t, M_hat_t)", None, tp.number(s["mean d"])],
                     [prefix + "max position error [m]", None, tp.number(s["max position error"])],
                     [prefix + "mean angle major axis - motion [deg]", None, tp.number(s["mean misalignment"])],
                     [prefix + "fraction of motion with the major axis > 45 deg off", None,
                      tp.number(s["perpendicular"])],
                     [prefix + "min compatibility index along the motion [m/s per rad/s]", None,
                      tp.number(s["min compatibility"])],
                     [prefix + "max norm(x_dot - x_dot_hat) [m/s]", None, tp.number(s["max velocity error"])],
                     [prefix + "largest single-step joint change [rad]", None, tp.number(s["max step change"])]]

    peak = float(np.linalg.norm(desired_velocity(ref["fast"]), axis=1).max())
    t, v = summary["nominal", "tracking"], summary["nominal", "volume"]
    ft, fv = summary["fast", "tracking"], summary["fast", "volume"]
    c = summary["nominal", "compatibility"]
    notes = ("Ours against the paper's claims. (1) Volume maximisation ignores the shape: its major axis is "
             "more than 45 degrees off the direction of motion during %.0f%% of the motion (tracking: %.0f%%), "
             "mean angle %.3g against %.3g degrees for the tracker (the paper: 'often perpendicular'). %s "
             "(2) With the fast profile and K_x = %s/s, the largest velocity error is %.3g m/s for the tracker "
             "and %.3g m/s for volume maximisation, the largest position error %.3g against %.3g m; the paper "
             "reports the volume arm becoming unstable, %s. (3) The compatibility index along the motion "
             "reaches a minimum of %.3g m/s per rad/s (tracker %.3g) and its mean d to the desired ellipsoids "
             "is %.3g (tracker %.3g, volume %.3g); the paper notes that it favours flat ellipsoids near "
             "singularities. The "
             "path, ellipsoids, gains and gradient steps are ours (the paper prints none): we tried the desired "
             "eigenvalues (20, 2), (30, 5), (40, 10), (60, 15) and (60, 10): with (60, 15) the tracker gets closer "
             "to the desired ellipsoids (mean d 0.885 against 1.16 for the volume arm) but its position task "
             "breaks down (0.5 m error, a joint jump), as with K_M >= 2/s; (60, 10) with K_M = 1/s keeps it "
             "stable, at a mean d no better than the baselines' (an open problem of our setup: the nullspace "
             "term near singular position Jacobians), and the baselines' steps so that "
             "their peak joint speed equals the tracker's (not tuned against them). No published numbers "
             "(figures only)."
             % (100 * v["perpendicular"], 100 * t["perpendicular"], v["mean misalignment"], t["mean misalignment"],
                "As the paper." if v["perpendicular"] > t["perpendicular"] else "NOT as the paper.",
                tp.option(runs["fast"]["tracking"], "gain-x"), ft["max velocity error"], fv["max velocity error"],
                ft["max position error"], fv["max position error"],
                "which we reproduce" if fv["max velocity error"] > max(2 * ft["max velocity error"], 0.1 * peak)
                else "which we do NOT reproduce (this kinematic simulation has no joint velocity limits, and "
                     "the volume arm stays far from singularities)",
                c["min compatibility"], t["min compatibility"], c["mean d"], t["mean d"], v["mean d"]))
    r0 = ref["nominal"]
    eig = np.linalg.eigvalsh(r0["M"][0])
    setup = ("Two 8-DoF planar arms, links of 1 m, q0 = %s rad; L-shaped path from the tip of q0, %s m along "
             "+x then along +y, minimum-jerk legs of %s s (fast: half) sampled every %s s "
             "(data/paper/comparison_volume/make_reference.py). Position main task with feed-forward velocity, "
             "K_x = %s/s (fast: %s/s). In its nullspace: tracking of R diag(%s, %s) R^T along the motion with "
             "K_M = %s/s (geometric, Eq:ManipTrackSecTask), or the gradient of sqrt(det M) with step %s, or of "
             "the compatibility index along the leg's direction with step %s (Eq:GradientFormulation)."
             % (tp.option(runs["nominal"]["tracking"], "q0"), "%.3g" % (r0["x"][-1, 1] - r0["x"][0, 1]),
                "%.3g" % (r0["t"][-1] / 2), "%.3g" % (r0["t"][1] - r0["t"][0]),
                tp.option(runs["nominal"]["tracking"], "gain-x"), tp.option(runs["fast"]["tracking"], "gain-x"),
                "%.3g" % eig[1], "%.3g" % eig[0], tp.option(runs["nominal"]["tracking"], "gain-M"),
                tp.option(runs["nominal"]["volume"], "gain-M"), tp.option(runs["nominal"]["compatibility"], "gain-M")))
    tp.write_results(out, "comparison_volume", "Manipulability tracking vs volume and compatibility-index "
                     "maximisation", ["Fig:ComparisonVolume", "Fig:ComparisonVolumeVelocities",
                                      "Eq:ManipTrackSecTask", "Eq:GradientFormulation"], setup,
                     [{"caption": "L-shaped velocity profile on two 8-DoF planar arms (Fig:ComparisonVolume)",
                       "columns": ["quantity", "paper", "ours"], "rows": rows}],
                     ["comparison_volume.png", "comparison_volume_velocities.png"], notes)


if __name__ == "__main__":
    main(sys.argv[1])
