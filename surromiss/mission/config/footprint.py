"""``configuration.footprint``: generated from the settings declared beside the discipline."""
from surromiss.disciplines.footprint import FootprintSettings as SETTINGS  # noqa: F401

__all__ = ["SETTINGS"]
