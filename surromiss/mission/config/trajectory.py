"""``configuration.trajectory``: generated from the settings declared beside the discipline."""
from surromiss.disciplines.trajectory import TrajectorySettings as SETTINGS  # noqa: F401

__all__ = ["SETTINGS"]
