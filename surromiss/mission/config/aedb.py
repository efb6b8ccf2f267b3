"""``configuration.aedb``: generated from the settings declared beside the discipline."""
from surromiss.disciplines.aero.settings import AEDBSettings as SETTINGS  # noqa: F401

__all__ = ["SETTINGS"]
