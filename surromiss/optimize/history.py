"""Saving a study (:class:`StudyStorage`): through a repository when one is given, else as JSON files in a folder.

A repository is used through ``save_study(name, files, meta=...)`` (the interface of
:class:`surromiss.repository.Repository`): the files are ``result.json``
(:meth:`StudyResult.to_dict`) and ``history.json`` (the per-iteration history).
"""

from __future__ import annotations

import json
import logging
import os

from surromiss.optimize.result import write_json_atomic

log = logging.getLogger(__name__)


def save_study(result, name="study", repository=None, output_dir=None, links=None):
    """Save ``result`` (and its history); return where it went (paths or the repository's ids).

    ``links``: catalog ids the study derives from (``mission_id``, ``sample_set_id``, ...); in a
    repository they become the study's parents and part of its metadata.
    """
    saved = {}
    if repository is not None:
        record = result.to_dict()
        files = {"result.json": json.dumps(record, indent=1).encode(),
                 "history.json": json.dumps({"name": name, "history": record["history"]}, indent=1).encode()}
        meta = {"study": result.extra.get("study"), "n_evaluations": int(result.n_evaluations),
                "objectives": list(result.objective_names), "front_size": int(len(result.X))}
        links = dict(links or {})
        meta.update(links)
        parents = [v for k, v in links.items() if k.endswith("_id") and v]
        if hasattr(repository, "save_study"):
            saved["repository"] = repository.save_study(name, files, meta=meta, parents=parents)
        else:
            log.warning("the repository has no save_study method; writing JSON files instead")
            if output_dir is None:
                output_dir = os.path.join("studies", name)
    if output_dir is not None:
        os.makedirs(output_dir, exist_ok=True)
        saved["result"] = write_json_atomic(os.path.join(output_dir, "result.json"), result.to_dict())
        saved["history"] = write_json_atomic(os.path.join(output_dir, "history.json"),
                                             {"name": name, "history": result.history})
    result.extra["saved"] = {k: (v if isinstance(v, dict) else str(v)) for k, v in saved.items()}
    return saved


class StudyStorage:
    """Where a study's result and history go: a repository, a folder, both or nowhere.

    Any object with ``save(result, name) -> dict`` can replace it in a study.

    Parameters
    ----------
    repository : Repository or None
        Saved with ``repository.save_study`` (content-addressed, with ``links`` as parents).
    output_dir : str or path or None
        ``result.json`` and ``history.json`` written there (atomically).
    links : dict or None
        Catalog ids the study derives from (``mission_id``, ``sample_set_id``, ...).
    """

    def __init__(self, repository=None, output_dir=None, links=None):
        self.repository, self.output_dir, self.links = repository, output_dir, links

    def save(self, result, name="study"):
        """Save ``result``; return where it went (see :func:`save_study`)."""
        return save_study(result, name=name, repository=self.repository, output_dir=self.output_dir,
                          links=self.links)
