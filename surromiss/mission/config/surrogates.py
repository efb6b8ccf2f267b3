"""``configuration.surrogates``: the surrogate families and their cross-validation (read by ``surromiss fit``)."""
from dataclasses import dataclass
from typing import ClassVar

from surromiss.disciplines.settings import Settings, setting


@dataclass(frozen=True)
class SurrogateSettings(Settings):
    """``configuration.surrogates``: the one declaration of ``surromiss fit``'s defaults.

    :func:`surromiss.surrogates.cross_validate_models` requires ``cv``; ``fit`` and the demo pass
    this one. (The library's own out-of-sample folds are another setting,
    ``surromiss.surrogates.validation.INTERNAL_FOLDS``.)
    """

    section: ClassVar[str] = "surrogates"
    owner: ClassVar[str] = "the surrogates"

    models: tuple = setting(("kriging", "rbf", "rsm"), doc="surrogate families to fit")
    cv: int = setting(5, low=2, doc="cross-validation folds")


SETTINGS = SurrogateSettings
