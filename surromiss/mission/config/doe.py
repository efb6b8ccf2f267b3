"""``configuration.doe``: the sampling plan of a DOE (read by ``surromiss doe``)."""
from dataclasses import dataclass
from typing import ClassVar

from surromiss.disciplines.settings import Settings, setting


@dataclass(frozen=True)
class DOESettings(Settings):
    """``configuration.doe``: the one declaration of the DOE's defaults.

    :func:`surromiss.evaluate.run_doe` takes ``plan``, ``n`` and ``seed`` as required arguments
    (the generic layer may not import the mission), and its callers pass these values; the
    ``plan`` choices equal :data:`surromiss.sampling.PLANS` (tested; not imported, as the
    sampling module loads ``scipy.stats``).
    """

    section: ClassVar[str] = "doe"
    owner: ClassVar[str] = "the DOE"

    plan: str = setting("lhs", choices=("lhs", "sobol", "halton", "factorial", "ccd", "box-behnken", "random"),
                        doc="sampling plan")
    n: int = setting(60, low=1, doc="number of samples")
    seed: int = setting(0, doc="random seed")


SETTINGS = DOESettings
