"""The demo: the HORUS-2B choice of settings for the chain of :mod:`surromiss.pipeline`.

Nominal MDA (figures, DSM) -> DOE of the full MDA through a
:class:`~surromiss.evaluate.ProcessRunner` -> surrogates cross-validated, the best one stored ->
dynamic NSGA-II study with infill points evaluated on the true MDA -> the front verified (every
point a true evaluation, with the prediction made before it was evaluated) -> the study stored and
the HTML report written from the repository (:func:`surromiss.pipeline.run_chain`).

Progress goes to stderr; :func:`run_demo` returns where everything went.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from surromiss.errors import ConfigError
from surromiss.pipeline import ChainResult, ChainSettings, ConsoleProgress, run_chain

__all__ = ["DemoSettings", "DemoResult", "run_demo", "example_mission"]

#: objectives the demo uses in place of the mission's when its MDA cannot compute them
FALLBACK_OBJECTIVES = ("maximize corridor_mean_width", "maximize stable_fraction", "maximize max_lift_to_drag",
                       "minimize mass")
DemoResult = ChainResult


def example_mission(name: str = "horus2b") -> Path:
    """The path of a shipped example mission: the repository's ``examples/`` when present
    (a source checkout), else the package's ``surromiss/data/missions/``."""
    here = Path(__file__).resolve().parent
    for candidate in (here.parent / "examples" / f"{name}.toml", here / "data" / "missions" / f"{name}.toml"):
        if candidate.is_file():
            return candidate
    raise ConfigError(f"the example mission {name!r} is not shipped with this installation "
                      f"(looked in examples/ and surromiss/data/missions/)")


@dataclass(frozen=True)
class DemoSettings:
    """Sizes of the demo chain (None: the mission's ``configuration`` values).

    Parameters
    ----------
    n_doe : int or None
        DOE samples (default ``configuration.doe.n``).
    budget : int or None
        True MDA evaluations of the dynamic study (default ``configuration.optimization.budget``).
    n_init, batch_size : int
        Latin hypercube points the dynamic study adds to the DOE it starts from (default 0),
        and its infill batch.
    models : str or None
        Surrogate families cross-validated (default ``configuration.surrogates.models``).
    cv : int or None
        Folds (default ``configuration.surrogates.cv``).
    pop_size, n_gen : int
        NSGA-II on the surrogates.
    workers : int
        Processes of the runner.
    seed : int or None
        Default ``configuration.doe.seed``.
    """

    n_doe: int | None = None
    budget: int | None = None
    n_init: int = 0
    batch_size: int = 8
    models: str | None = None
    cv: int | None = None
    pop_size: int = 60
    n_gen: int = 50
    workers: int = 2
    seed: int | None = None

    @classmethod
    def quick(cls, **changes) -> "DemoSettings":
        """The reduced size of the test suite (under two minutes on two cores)."""
        base = cls(n_doe=10, budget=12, n_init=0, batch_size=3, models="kriging,rsm", cv=3, pop_size=24, n_gen=15)
        return replace(base, **changes)

    def validate(self):
        for key, low in (("n_doe", 4), ("budget", 4), ("n_init", 0), ("batch_size", 1), ("cv", 2),
                         ("pop_size", 4), ("n_gen", 1), ("workers", 1)):
            v = getattr(self, key)
            if v is None and key in ("n_doe", "budget", "cv"):
                continue
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < low:
                raise ConfigError(f"The '{key}' parameter of the demo must be an int >= {low}, got {v!r}.")
        if self.budget is not None and self.n_init > self.budget:
            raise ConfigError(f"The demo's n_init ({self.n_init}) exceeds its budget ({self.budget}).")

    def chain(self) -> ChainSettings:
        """These settings for :func:`surromiss.pipeline.run_chain`."""
        return ChainSettings(n_doe=self.n_doe, seed=self.seed, models=self.models, cv=self.cv, budget=self.budget,
                             n_init=self.n_init, batch_size=self.batch_size, pop_size=self.pop_size,
                             n_gen=self.n_gen, workers=self.workers, fallback_objectives=FALLBACK_OBJECTIVES,
                             name="demo")


def run_demo(mission=None, out_dir="surromiss-demo", settings: DemoSettings | None = None, *,
             progress: bool = True, runner=None) -> DemoResult:
    """Run the whole chain and write the HTML report.

    Parameters
    ----------
    mission : path-like or MissionSpec, optional
        Default: the shipped HORUS-2B example (:func:`example_mission`).
    out_dir : path-like
        Holds ``repository/`` (catalog, sample sets, models, studies) and ``report.html``.
    settings : DemoSettings, optional
    progress : bool
        Progress lines on stderr (and the DOE's progress bar).
    runner : Runner, optional
        Default: a :class:`~surromiss.evaluate.ProcessRunner` with ``settings.workers`` processes.
    """
    from surromiss.mission import load_mission

    settings = settings or DemoSettings()
    settings.validate()
    spec = mission if hasattr(mission, "design_space") else load_mission(mission or example_mission())
    return run_chain(spec, out_dir, settings.chain(), runner=runner,
                     progress=ConsoleProgress("demo", 6, enabled=progress))
