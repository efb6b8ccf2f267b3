"""DOE step: the mission version, then a sample set of its MDA (parent: the version)."""

from __future__ import annotations

from dataclasses import dataclass, field

from surromiss.errors import ConfigError

__all__ = ["DoeStep", "mission_function", "mission_value", "run_doe_step"]


def mission_function(spec, mda=None):
    """The mission's MDA as a picklable function (:meth:`surromiss.mda.MDA.as_function`).

    ``mda``: an MDA already built (default: the disciplines installed, missing ones skipped).
    """
    try:
        from surromiss.mda import MissionFunction
    except ImportError as exc:
        raise ConfigError(f"the MDA (surromiss.mda) is not available in this installation: {exc}") from None
    return mda.as_function() if mda is not None else MissionFunction(spec, allow_missing=True)


def mission_value(spec, key, given=None):
    """``given`` unless None, else the mission's value of setting ``key`` (e.g.
    ``configuration.doe.n``: the validated spec holds the schema's declared default when the file
    is silent); the pipeline has no default of its own."""
    if given is not None:
        return given
    value = spec.nominal().get(key)
    if value is None:
        raise ConfigError(f"the mission {spec.name!r} gives no {key} and none was given")
    return value


@dataclass
class DoeStep:
    """What :func:`run_doe_step` stored: the mission version and the sample set (with its run report)."""

    mission_id: str
    mission_version: int
    sample_set_id: str
    report: object = field(repr=False)


def run_doe_step(spec, repo, *, n=None, plan=None, seed=None, runner=None, function=None, progress=None,
                 retry_failed=False) -> DoeStep:
    """Store the mission version, then a DOE of its MDA as a sample set whose parent is that version.

    Parameters
    ----------
    spec : MissionSpec
    repo : Repository
    n, plan, seed
        The sampling plan (:func:`surromiss.sampling.sample`); None: the mission's
        ``configuration.doe`` value.
    runner : Runner, optional
        Default: :func:`surromiss.evaluate.run_doe`'s.
    function : callable, optional
        The MDA function (default :func:`mission_function`).
    progress, retry_failed
        As :func:`surromiss.evaluate.run_doe`.
    """
    from surromiss.evaluate import run_doe

    version = repo.save_mission(spec)
    function = function if function is not None else mission_function(spec)
    n, plan, seed = (mission_value(spec, f"configuration.doe.{k}", v) for k, v in (("n", n), ("plan", plan),
                                                                                   ("seed", seed)))
    report = run_doe(function, plan=plan, n=int(n), seed=int(seed), runner=runner, store=repo, parents=[version["id"]],
                     retry_failed=retry_failed, progress=progress)
    return DoeStep(version["id"], int(version["version"]), report.set_id, report)
