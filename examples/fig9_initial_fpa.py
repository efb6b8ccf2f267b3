"""The paper's Fig. 9: feasible entry flight-path angles of HORUS-2B vs entry velocity, and the
ballistic-coefficient x FPA envelope of ballistic entries (skip / limit violation / feasible).

Every (velocity, FPA) entry is propagated to the TAEM energy (lift up, alpha 40 deg, US76, rotating Earth, entry
at 100 km, heading 45 deg) in one batch; the yellow band is the feasible region.

    python examples/fig9_initial_fpa.py [--out out/] [--nv 8] [--ng 24]
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out")
    ap.add_argument("--nv", type=int, default=8)
    ap.add_argument("--ng", type=int, default=24)
    ap.add_argument("--quick", action="store_true", help="reduced sizes (the test suite's): 4 x 12 grid")
    args = ap.parse_args(argv)
    if args.quick:
        args.nv, args.ng = 4, 12
    from surromiss.disciplines.base import schema_default
    from surromiss.disciplines.corridor import CorridorSettings, Limits, Vehicle
    from surromiss.environment import US76, Planet
    from surromiss.flight.entry import entry_envelope, initial_fpa_range
    from surromiss.flight.tables import AtmosphereTable, FixedAlphaAero, TrimmedAero

    veh, lim = Vehicle(26029.0, 110.0, 0.8), Limits(10e3, 530e3, 2.5)
    aero = TrimmedAero.from_trim_line(FixedAlphaAero.from_table(40.0))
    atm, planet = AtmosphereTable(US76()), Planet()
    entry = {k: schema_default(f"mission.entry.{k}") for k in ("latitude", "heading")}  # the mission file's defaults
    v = np.linspace(6.5e3, 7.9e3, args.nv)
    g = np.radians(np.linspace(-4.0, -0.1, args.ng))
    out_v, _ = entry_envelope(planet, atm, g, velocities=v, altitude=100e3, aero=aero, vehicle=veh, limits=lim,
                              max_time=2000.0, **entry)
    beta = np.geomspace(50.0, 2000.0, args.nv)
    # ballistic entries (no lift) peak near 7-8 g from 7.5 km/s: capsule-like limits for this panel
    capsule, cap_lim = Vehicle(5000.0, 10.0, 1.0), Limits(60e3, 2.0e6, 8.0)
    out_b, _ = entry_envelope(planet, atm, g, ballistic_coefficients=beta, altitude=100e3, velocity=7500.0,
                              vehicle=capsule, limits=cap_lim, max_time=2000.0, **entry)
    rng = initial_fpa_range(veh, lim, aero, atm, planet, 100e3, 7500.0, n_fpa=CorridorSettings.default("n_fpa"),
                            **entry)
    cmap = ListedColormap(["gold", "0.6", "indianred"])
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.5))
    ax.pcolormesh(v / 1e3, np.degrees(g), out_v.T, cmap=cmap, vmin=0, vmax=2, shading="nearest")
    if rng.feasible:
        ax.axhspan(np.degrees(rng.load_limit), np.degrees(rng.skip_limit), xmin=0, xmax=1, fill=False, ec="k", ls="--")
        ax.plot([7.5], [np.degrees(rng.recommended)], "k*", ms=10, label="EC's initial FPA at 7.5 km/s")
        ax.legend(fontsize=8)
    ax.set_xlabel("entry velocity [km/s]")
    ax.set_ylabel("entry flight-path angle [deg]")
    ax.set_title("HORUS-2B: feasible (yellow), skip (grey), limits exceeded (red)")
    bx.pcolormesh(beta, np.degrees(g), out_b.T, cmap=cmap, vmin=0, vmax=2, shading="nearest")
    bx.set_xscale("log")
    bx.set_xlabel("ballistic coefficient [kg/m^2]")
    bx.set_ylabel("entry flight-path angle [deg]")
    bx.set_title("ballistic entries at 7.5 km/s (R_n 1 m; 60 kPa, 2 MW/m^2, 8 g)")
    fig.tight_layout()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "fig9_initial_fpa.png", dpi=110)
    print(f"HORUS-2B at 7.5 km/s: feasible FPA [{np.degrees(rng.load_limit):.2f}, {np.degrees(rng.skip_limit):.2f}] "
          f"deg, initial FPA {np.degrees(rng.recommended):.2f} deg; written {out / 'fig9_initial_fpa.png'}")


if __name__ == "__main__":
    main()
