"""``configuration.fqa``: generated from the settings declared beside the discipline."""
from surromiss.disciplines.fqa import FQASettings as SETTINGS  # noqa: F401

__all__ = ["SETTINGS"]
