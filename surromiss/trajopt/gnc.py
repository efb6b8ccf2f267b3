"""GNC translation (paper Section III.A): reference profiles fitted to an optimal trajectory.

A guidance system flies a reference profile — drag versus energy (EAGLE-type entry
guidance), or bank versus energy — defined by a few coefficients. :func:`fit_profile` fits
a Chebyshev (or plain power) polynomial in the normalised energy ``s = (E0 - E)/(E0 - Ef)``
(0 at entry, 1 at the final point) by least squares, reports the fit error, and
:meth:`ProfileFit.save` writes the coefficients to a small JSON file that a guidance system
can read::

    {"format": "surromiss.gnc_profile/1", "quantity": "drag", "unit": "m/s^2",
     "independent": "normalised_energy", "energy_range": [E0, Ef], "basis": "chebyshev",
     "degree": 8, "coefficients": [...], "rms_error": ..., "max_error": ...}

Evaluate it as ``numpy.polynomial.chebyshev.chebval(2 s - 1, coefficients)``.
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import asdict, dataclass

import numpy as np
from numpy.polynomial import chebyshev, polynomial

from surromiss.disciplines.trajectory import TrajectorySettings
from surromiss.errors import ConfigError

_DEGREE = TrajectorySettings.default("profile_degree")

FORMAT = "surromiss.gnc_profile/1"


@dataclass(frozen=True)
class ProfileFit:
    """A fitted reference profile ``y(E)``.

    Attributes
    ----------
    quantity, unit : str
    energy_range : (E0, Ef)
        Specific energy at s = 0 and s = 1 [J/kg].
    basis : {"chebyshev", "power"}
    degree : int
    coefficients : tuple of float
    rms_error, max_error : float
        Of the fit on the trajectory's points, in ``unit``.
    relative_rms_error : float
        ``rms_error`` over the range of the data.
    """

    quantity: str
    unit: str
    energy_range: tuple
    basis: str
    degree: int
    coefficients: tuple
    rms_error: float
    max_error: float
    relative_rms_error: float

    def normalised(self, energy):
        e0, ef = self.energy_range
        return (e0 - np.asarray(energy, dtype=float)) / (e0 - ef)

    def evaluate(self, energy):
        """The profile at specific energies ``energy`` [J/kg]."""
        s = self.normalised(energy)
        if self.basis == "chebyshev":
            return chebyshev.chebval(2 * s - 1, self.coefficients)
        return polynomial.polyval(s, self.coefficients)

    def to_dict(self) -> dict:
        d = asdict(self)
        d.update(format=FORMAT, independent="normalised_energy", energy_range=list(self.energy_range),
                 coefficients=list(self.coefficients),
                 evaluation=("chebval(2*s - 1, coefficients)" if self.basis == "chebyshev"
                             else "polyval(s, coefficients)") + ", s = (E0 - E) / (E0 - Ef)")
        return d

    def save(self, path) -> None:
        """Write the profile as JSON (atomically)."""
        text = json.dumps(self.to_dict(), indent=2)
        folder = os.path.dirname(os.path.abspath(str(path)))
        os.makedirs(folder, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
        with os.fdopen(fd, "w") as fh:
            fh.write(text + "\n")
        os.replace(tmp, path)

    @classmethod
    def load(cls, path) -> "ProfileFit":
        with open(path) as fh:
            d = json.load(fh)
        if d.get("format") != FORMAT:
            raise ConfigError(f"{path}: not a {FORMAT} file (format {d.get('format')!r}).")
        return cls(d["quantity"], d["unit"], tuple(d["energy_range"]), d["basis"], int(d["degree"]),
                   tuple(d["coefficients"]), d["rms_error"], d["max_error"], d["relative_rms_error"])


def fit_profile(energy, values, *, quantity="drag", unit="m/s^2", degree: int = _DEGREE, basis: str = "chebyshev",
                energy_range=None) -> ProfileFit:
    """Least-squares polynomial fit of ``values`` against specific ``energy``.

    Parameters
    ----------
    energy, values : array-like (n,)
    degree : int >= 0, < n
        Default: ``configuration.trajectory.profile_degree`` (:class:`~surromiss.disciplines.trajectory.TrajectorySettings`).
    basis : {"chebyshev", "power"}
    energy_range : (E0, Ef), optional
        Defaults to the first and last energy.
    """
    e = np.asarray(energy, dtype=float).ravel()
    y = np.asarray(values, dtype=float).ravel()
    if e.shape != y.shape or e.size < 2:
        raise ConfigError(f"fit_profile needs energy and values of the same length >= 2, got {e.shape} and {y.shape}.")
    if not (isinstance(degree, int) and not isinstance(degree, bool) and 0 <= degree < e.size):
        raise ConfigError(f"The 'degree' parameter of fit_profile must be an int in [0, {e.size - 1}], got {degree!r}.")
    if basis not in ("chebyshev", "power"):
        raise ConfigError(f"The 'basis' parameter of fit_profile must be 'chebyshev' or 'power', got {basis!r}.")
    ok = np.isfinite(e) & np.isfinite(y)
    e, y = e[ok], y[ok]
    e0, ef = energy_range if energy_range is not None else (float(e[0]), float(e[-1]))
    if e0 == ef:
        raise ConfigError("fit_profile needs an energy range of non-zero width.")
    s = (e0 - e) / (e0 - ef)
    if basis == "chebyshev":
        coef = chebyshev.chebfit(2 * s - 1, y, degree)
        fit = chebyshev.chebval(2 * s - 1, coef)
    else:
        coef = polynomial.polyfit(s, y, degree)
        fit = polynomial.polyval(s, coef)
    res = fit - y
    rms = float(np.sqrt(np.mean(res ** 2)))
    span = float(np.ptp(y)) or 1.0
    return ProfileFit(quantity, unit, (float(e0), float(ef)), basis, int(degree), tuple(float(c) for c in coef), rms,
                      float(np.max(np.abs(res))), rms / span)


def trajectory_profiles(phase_solution, model=None, planet=None, *, degree: int = _DEGREE, n_samples: int = 400) -> dict:
    """Drag-vs-energy and bank-vs-energy profiles of an entry trajectory.

    ``phase_solution`` needs states ``h``, ``V`` (and ``sigma`` for the bank profile);
    ``model`` an :class:`~surromiss.trajopt.problems.entry.EntryModel` for the drag. The
    trajectory is resampled on ``n_samples`` times with the collocation interpolant.
    """
    t = np.linspace(phase_solution.t0, phase_solution.tf, n_samples)
    x = phase_solution.interpolate(t)
    planet = planet if planet is not None else getattr(model, "planet", None)
    if planet is None:
        raise ConfigError("trajectory_profiles needs a planet (or an EntryModel that has one).")
    energy = 0.5 * x["V"] ** 2 - planet.mu / (planet.radius + x["h"])
    out = {}
    if model is not None:
        drag = model.numeric(x["h"], x["V"])["D"]
        out["drag"] = fit_profile(energy, drag, quantity="drag", unit="m/s^2", degree=degree)
    if "sigma" in x:
        out["bank"] = fit_profile(energy, np.degrees(x["sigma"]), quantity="bank", unit="deg", degree=degree)
    out["_samples"] = {"time": t, "energy": energy, **({"drag": drag} if model is not None else {}),
                       **({"bank_deg": np.degrees(x["sigma"])} if "sigma" in x else {})}
    return out


def export_profiles(fits: dict, folder) -> list:
    """Write every :class:`ProfileFit` of ``fits`` as ``<folder>/<quantity>_profile.json``; the paths."""
    paths = []
    for name, fit in fits.items():
        if isinstance(fit, ProfileFit):
            p = os.path.join(str(folder), f"{fit.quantity}_profile.json")
            fit.save(p)
            paths.append(p)
    return paths
