"""``configuration.geom``: generated from the settings declared beside the discipline."""
from surromiss.disciplines.geom.settings import GeomSettings as SETTINGS  # noqa: F401

__all__ = ["SETTINGS"]
