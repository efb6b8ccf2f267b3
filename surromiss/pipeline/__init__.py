"""The chain DOE -> fit -> study -> verification -> report, as functions on stored artefacts.

Each step takes a :class:`~surromiss.repository.Repository` and catalogue ids, stores what it
makes, and returns its ids in a small dataclass, so that the chain can be cut anywhere and resumed
from the store (``surromiss doe``, ``fit``, ``optimize``, ``report``, the demo and the examples all
call these functions):

- :func:`run_doe_step`: the mission version, then a sample set of the MDA (parent: the version);
- :func:`fit_step`: surrogate families cross-validated on a sample set, stored (parent: the set);
- :func:`study_step`: a static or dynamic study, from a new design, a stored sample set or a
  stored model (parents: mission version, sample set, model), its front verified on the true MDA;
- :func:`report_step`: the study's HTML report with the chain of ids.

Generic over missions: the mission's MDA is only reached through :func:`mission_function`.
"""

from surromiss.pipeline.chain import ChainResult, ChainSettings, ConsoleProgress, run_chain, study_goals
from surromiss.pipeline.columns import choose_columns, default_outputs
from surromiss.pipeline.doe import DoeStep, mission_function, mission_value, run_doe_step
from surromiss.pipeline.fit import (FAMILIES, FitStep, FrameFit, fit_frame, fit_models, fit_step, make_families,
                                    store_models)
from surromiss.pipeline.study import (StudyStep, prior_samples, report_step, save_study_step, study_step,
                                      warm_start_surrogate)

__all__ = ["ChainResult", "ChainSettings", "ConsoleProgress", "DoeStep", "FAMILIES", "FitStep", "StudyStep",
           "choose_columns", "default_outputs", "FrameFit", "fit_frame", "fit_models", "fit_step", "make_families", "mission_function",
           "mission_value", "prior_samples", "report_step", "run_chain", "run_doe_step", "save_study_step",
           "store_models", "study_goals", "study_step", "warm_start_surrogate"]
