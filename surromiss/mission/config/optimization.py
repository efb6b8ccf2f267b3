"""``configuration.optimization``: the optimisation study (read by ``surromiss optimize``)."""
from dataclasses import dataclass
from typing import ClassVar

from surromiss.disciplines.settings import Settings, setting


@dataclass(frozen=True)
class OptimizationSettings(Settings):
    """``configuration.optimization``: the one declaration of the study's defaults.

    The studies (:mod:`surromiss.optimize`) require ``budget`` and take ``seed=None`` as fresh
    entropy; ``surromiss optimize``, the pipeline and the demo pass these values.
    """

    section: ClassVar[str] = "optimization"
    owner: ClassVar[str] = "the optimisation"

    objectives: tuple = setting(("minimize dry_mass", "maximize footprint_area"),
                                doc="objectives, e.g. 'minimize dry_mass', 'maximize footprint_area'")
    constraints: tuple = setting((), doc="constraints, e.g. 'corridor_min_width >= 0'")
    budget: int = setting(150, low=1, doc="true MDA evaluations")
    mode: str = setting("dynamic", choices=("dynamic", "static"),
                        doc="static: one DOE then optimise; dynamic: adaptive refinement")
    seed: int = setting(0, doc="random seed")


SETTINGS = OptimizationSettings
