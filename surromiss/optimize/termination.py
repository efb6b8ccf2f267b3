"""When a dynamic study stops: a budget of true evaluations and optional convergence tests.

A termination is any object with an int attribute ``budget`` (true evaluations, a hard cap the
study never exceeds) and a method ``stop_reason(history) -> str or None``, called after every
infill iteration with the study's history (a list of dicts: ``iteration``, ``n_true_evals``,
``hypervolume`` of the verified front, ``infill_rel_error``...); a string stops the study and is
recorded as its ``stop_reason``. Subclass :class:`Termination` to write one.
"""

from __future__ import annotations

import numpy as np

from surromiss.errors import ConfigError


class Termination:
    """Budget of true evaluations, optionally infill-error tolerance and hypervolume stagnation.

    Parameters
    ----------
    budget : int
        True evaluations, never exceeded (prior evaluations are not counted). Required: a budget
        has no generic default (the mission's is ``configuration.optimization.budget``).
    tol : float or None
        Stop when the largest infill error, relative to each objective's range, is below this.
    hv_patience : int or None
        Stop when the verified hypervolume has grown by less than ``hv_rtol`` (relative) over the
        last ``hv_patience`` iterations.
    hv_rtol : float, default 1e-3
    """

    def __init__(self, budget, *, tol=None, hv_patience=None, hv_rtol=1e-3):
        self.budget, self.tol, self.hv_patience, self.hv_rtol = budget, tol, hv_patience, hv_rtol

    def validate(self, owner="Termination"):
        """Check the settings (raises :class:`~surromiss.errors.ConfigError`); return self."""
        if self.tol is not None and (isinstance(self.tol, bool) or not isinstance(self.tol, (int, float))
                                     or not self.tol > 0):
            raise ConfigError(f"The 'tol' parameter of {owner} must be a float > 0 or None, got {self.tol!r}.")
        p = self.hv_patience
        if p is not None and (isinstance(p, bool) or not isinstance(p, (int, np.integer)) or p < 1):
            raise ConfigError(f"The 'hv_patience' parameter of {owner} must be an int >= 1 or None, got {p!r}.")
        r = self.hv_rtol
        if isinstance(r, bool) or not isinstance(r, (int, float)) or not np.isfinite(r) or r < 0:
            raise ConfigError(f"The 'hv_rtol' parameter of {owner} must be a float >= 0, got {r!r}.")
        return self

    def stop_reason(self, history):
        """``"tol"``, ``"hv_stagnation"`` or None (go on) after the last record of ``history``."""
        last = history[-1]
        err = last.get("infill_rel_error")
        if self.tol is not None and err is not None and err < self.tol:
            return "tol"
        p = self.hv_patience
        if p is not None and len(history) > p:
            old, new = history[-1 - p]["hypervolume"], last["hypervolume"]
            if new - old <= self.hv_rtol * max(abs(old), 1e-300):
                return "hv_stagnation"
        return None
