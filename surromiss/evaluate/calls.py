"""Picklable adapters that workers unpickle; kept free of heavy imports (fast worker start)."""

from __future__ import annotations

__all__ = ["DesignCall"]


class DesignCall:
    """Runner item ``{"x": [...], "case": k}`` -> ``function(design_dict[, case=k])``.

    With ``as_dict=False`` the function receives ``x`` as a float array instead (one design, or
    the ``(n, d)`` rows of a vectorised call).
    """

    def __init__(self, function, names, pass_case, as_dict=True):
        self.function = function
        self.names = list(names)
        self.pass_case = pass_case
        self.as_dict = as_dict

    def __call__(self, item):
        if self.as_dict:
            design = dict(zip(self.names, item["x"]))
        else:
            import numpy as np

            design = np.asarray(item["x"], dtype=float)
        if self.pass_case:
            return self.function(design, case=item["case"])
        return self.function(design)
