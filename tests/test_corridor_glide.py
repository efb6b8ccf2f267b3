import numpy as np

from surromiss.disciplines.corridor import Limits, Vehicle, entry_corridor
from surromiss.environment import US76, Planet
from surromiss.flight.entry import FEASIBLE, SKIP, VIOLATION, entry_envelope, initial_fpa_range
from surromiss.flight.tables import AtmosphereTable, FixedAlphaAero, TrimmedAero

HORUS = Vehicle(26029.0, 110.0, 0.8)
LIMITS = Limits(10e3, 530e3, 2.5)
AERO = TrimmedAero.from_trim_line(FixedAlphaAero.from_table(40.0))
ATM = AtmosphereTable(US76())


def test_fpa_tracking_glide_settles_on_equilibrium_glide():
    p = Planet().non_rotating()
    eg = entry_corridor(HORUS, LIMITS, AERO, ATM, p, 100e3, 7500.0, 30e3, 600.0, n_levels=60)
    tr = entry_corridor(HORUS, LIMITS, AERO, ATM, p, 100e3, 7500.0, 30e3, 600.0, n_levels=60,
                        lower_bound="fpa_tracking",
                        fpa_tracking=dict(entry_altitude=100e3, entry_velocity=7500.0, entry_fpa=np.radians(-1.2),
                                          latitude=0.0, longitude=0.0, heading=np.radians(45.0), gain=1e-6,
                                          reference_fpa=0.0))
    assert tr.lower_model == "fpa_tracking"
    s = np.linspace(0, 1, 60)
    mid = (s > 0.4) & (s < 0.9)
    # gamma ~ 0 glide: within 15 % of the equilibrium glide (gamma-dot and the FPA itself differ slightly)
    np.testing.assert_allclose(tr.drag_lower[mid], eg.drag_lower[mid], rtol=0.15)


def test_initial_fpa_range_and_envelope():
    p = Planet()
    r = initial_fpa_range(HORUS, LIMITS, AERO, ATM, p, 120e3, 7800.0, n_fpa=12, fpa_min=np.radians(-4.0),
                          fpa_max=np.radians(-0.2), max_time=1500.0, latitude=0.0,
                          heading=np.radians(45.0))
    # near-orbital at 120 km: the shallowest entries skip, the steepest exceed the heat flux
    assert r.outcome[-1] == SKIP and r.outcome[0] == VIOLATION
    if r.feasible:
        assert r.load_limit <= r.recommended <= r.skip_limit
    out, _ = entry_envelope(p, ATM, np.radians([-0.5, -3.0, -8.0]), ballistic_coefficients=[100.0, 3000.0],
                            altitude=100e3, velocity=7500.0, vehicle=HORUS, limits=LIMITS, max_time=1500.0,
                            latitude=0.0, heading=np.radians(45.0))
    assert out.shape == (2, 3)
    # steep ballistic entries exceed the 2.5 g load limit whatever the ballistic coefficient
    assert out[0, 2] == VIOLATION and out[1, 2] == VIOLATION
    assert set(np.unique(out)) <= {FEASIBLE, SKIP, VIOLATION}
