"""The user module: mission files, parameter kinds, the design space."""

from surromiss.design_space import DesignSpace
from surromiss.mission.spec import (
    ConcreteMission,
    MissionSpec,
    Parameter,
    load_mission,
    parse_mission,
)
from surromiss.mission.units import parse_quantity, parse_unit

__all__ = ["ConcreteMission", "DesignSpace", "MissionSpec", "Parameter", "load_mission", "parse_mission",
           "parse_quantity", "parse_unit"]
