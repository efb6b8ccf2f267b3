"""The paper's Fig. 8: HORUS-2B entry corridor (100 km / 7.5 km/s to 30 km / 0.6 km/s, US76).

Left: drag-energy space (each constraint system dashed, the bounds solid, the Eq. 17 drag
profiles of FE in grey); right: altitude-velocity of the bounds, coloured by active constraint.

    python examples/fig8_corridor.py [--out out/] [--alpha 40] [--n 200]
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLORS = {"dynamic_pressure": "tab:blue", "heat_flux": "tab:red", "load_factor": "tab:green",
          "equilibrium_glide": "tab:purple"}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out")
    ap.add_argument("--alpha", type=float, default=40.0, help="constant angle of attack [deg]")
    ap.add_argument("--n", type=int, default=200, help="energy levels")
    ap.add_argument("--quick", action="store_true", help="reduced sizes (the test suite's): 60 energy levels")
    args = ap.parse_args(argv)
    if args.quick:
        args.n = 60
    from surromiss.disciplines.corridor import CONSTRAINTS, Limits, Vehicle, entry_corridor
    from surromiss.disciplines.footprint import drag_profiles
    from surromiss.environment import US76, Planet

    from surromiss.flight.tables import FixedAlphaAero

    c = entry_corridor(Vehicle(26029.0, 110.0, 0.8), Limits(10e3, 530e3, 2.5), FixedAlphaAero.from_table(args.alpha),
                       US76(), Planet(), 100e3, 7500.0, 30e3, 600.0, n_levels=args.n)
    e = c.levels / 1e6
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.5))
    _, P = drag_profiles(c, 11)
    ax.plot(e, P, color="0.8", lw=0.7)
    for i, name in enumerate(CONSTRAINTS):
        ax.plot(e, c.drag[i], "--", color=COLORS[name], lw=1, label=name.replace("_", " "))
    ax.plot(e, c.drag_upper, "k-", lw=2, label="upper bound")
    ax.plot(e, c.drag_lower, "k-.", lw=2, label="lower bound")
    ax.fill_between(e, c.drag_lower, np.minimum(c.drag_upper, 1e3), where=c.open, color="gold", alpha=0.3)
    ax.set_xlabel("specific energy [MJ/kg]")
    ax.set_ylabel("drag acceleration [m/s^2]")
    ax.set_ylim(0, 1.2 * np.nanmax(np.where(np.isfinite(c.drag_upper), c.drag_upper, np.nan)))
    ax.invert_xaxis()
    ax.legend(fontsize=8)
    ax.set_title(f"HORUS-2B entry corridor (alpha {args.alpha:g} deg): {'open' if c.is_open else 'closed'}")
    for name, col in COLORS.items():
        sel = c.active_constraint == name
        if sel.any():
            bx.scatter(c.velocity_upper[sel] / 1e3, c.altitude_upper[sel] / 1e3, s=6, color=col,
                       label=f"upper: {name.replace('_', ' ')}")
    bx.plot(c.velocity_lower / 1e3, c.altitude_lower / 1e3, "k-.", label="lower: equilibrium glide")
    bx.set_xlabel("velocity [km/s]")
    bx.set_ylabel("altitude [km]")
    bx.invert_xaxis()
    bx.legend(fontsize=8)
    fig.tight_layout()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "fig8_corridor.png", dpi=110)
    print(f"corridor {'open' if c.is_open else 'closed'}; min width {c.min_width:.3f} m/s^2, "
          f"mean width {c.mean_width:.3f} m/s^2; written {out / 'fig8_corridor.png'}")


if __name__ == "__main__":
    main()
