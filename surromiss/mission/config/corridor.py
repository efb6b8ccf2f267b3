"""``configuration.corridor``: generated from the settings declared beside the discipline."""
from surromiss.disciplines.corridor import CorridorSettings as SETTINGS  # noqa: F401

__all__ = ["SETTINGS"]
