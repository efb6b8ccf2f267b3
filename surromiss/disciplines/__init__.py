"""The disciplines of the MDA (GEOM, AEDB, FQA, EC, FE, TO), one module each."""

from surromiss.disciplines.base import Discipline, Flag, Variable

__all__ = ["Discipline", "Flag", "Variable"]
