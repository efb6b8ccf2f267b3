"""What a study returns: the verified front (true evaluations only) with predictions and errors."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field

import numpy as np

from surromiss.optimize.indicators import nondominated_mask
from surromiss.optimize.problems import archive_arrays


@dataclass
class StudyResult:
    """Verified front of a study.

    Attributes
    ----------
    X : (k, d) array
        Designs of the front, every one evaluated on the true function.
    F : (k, n_obj) array
        True objective values, in each output's own sign (maximised outputs positive).
    G : (k, n_con) array
        True numeric constraint values as ``g <= 0``.
    predicted : dict
        ``F`` (surrogate prediction at those designs, own sign), ``F_std``, ``error``
        (true - predicted), ``band`` (cross-validated error band per objective) and ``source``
        (``"infill"``: predicted before the point was evaluated; ``"cv"``: cross-validated
        prediction of a sample the model was fitted on).
    trusted : (k,) bool
        The verified error is inside the cross-validated band for every objective.
    history : list of dict
        Per iteration: ``n_true_evals``, ``hypervolume`` of the verified front, infill errors.
    n_evaluations : int
        True evaluations spent.
    """

    X: np.ndarray
    F: np.ndarray
    G: np.ndarray
    predicted: dict
    trusted: np.ndarray
    history: list
    n_evaluations: int
    variable_names: tuple = ()
    objective_names: tuple = ()
    constraint_names: tuple = ()
    ref_point: np.ndarray = None
    extra: dict = field(default_factory=dict)
    archive: object = None

    def to_dict(self) -> dict:
        """JSON-ready dict (arrays as lists; the full archive as ``evaluations``)."""
        d = {
            "variable_names": list(self.variable_names),
            "objective_names": list(self.objective_names),
            "constraint_names": list(self.constraint_names),
            "n_evaluations": int(self.n_evaluations),
            "front": {"X": self.X, "F": self.F, "G": self.G, "trusted": self.trusted},
            "predicted": self.predicted,
            "history": self.history,
            "ref_point": self.ref_point,
            "extra": self.extra,
        }
        if self.archive is not None:
            a = self.archive
            d["evaluations"] = {"X": a.X, "values": a.values, "errors": a.errors, "source": a.source,
                                "iteration": a.iteration}
        return _jsonable(d)

    def to_json(self, path) -> str:
        """Write :meth:`to_dict` to ``path`` atomically (temp file + rename); return the path."""
        return write_json_atomic(path, self.to_dict())


def write_json_atomic(path, obj) -> str:
    """Write ``obj`` as JSON to ``path`` (temp file, fsync, rename: never half-written); return the path."""
    from surromiss.repository.files import atomic_write_bytes

    path = os.fspath(path)
    atomic_write_bytes(path, json.dumps(_jsonable(obj), indent=1).encode(), overwrite=True)
    return path


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if np.isfinite(v) else None
    return obj


def verified_front(spec, space, archive, surrogates, history, ref_point=None, extra=None):
    """Build the :class:`StudyResult` from everything evaluated.

    The front is the set of feasible true evaluations non-dominated among all of them. Each
    point carries the prediction made before it was evaluated (infill) or, for the samples the
    model was fitted on, the cross-validated prediction.
    """
    F, G, valid, _ = archive_arrays(spec, archive)
    idx = np.flatnonzero(valid)
    if len(idx):
        idx = idx[nondominated_mask(F[idx])]
    n_obj = spec.n_obj
    pred = archive.pred_F[idx].copy() if len(idx) else np.zeros((0, n_obj))
    pred_std = archive.pred_std[idx].copy() if len(idx) else np.zeros((0, n_obj))
    source = np.where(np.all(np.isfinite(pred), axis=1), "infill", "cv").tolist() if len(idx) else []
    band = np.full(n_obj, np.inf)
    if surrogates is not None:
        band = surrogates.f_model.cv_band()
        cvp = _cv_predictions(surrogates, archive)
        for r, i in enumerate(idx):
            if source[r] == "cv":
                pred[r] = cvp[i]
    err_min = F[idx] - pred
    trusted = np.all(np.abs(err_min) <= band, axis=1) if len(idx) else np.zeros(0, bool)
    signs = np.array([o.sign for o in spec.objectives])
    predicted = {"F": pred * signs, "F_std": pred_std, "error": err_min * signs, "band": band,
                 "source": source}
    n_prior = sum(src == "prior" for src in archive.source)
    return StudyResult(
        X=archive.X[idx], F=F[idx] * signs, G=G[idx], predicted=predicted, trusted=trusted,
        history=history, n_evaluations=len(archive) - n_prior, variable_names=space.names,
        objective_names=tuple(o.name for o in spec.objectives),
        constraint_names=tuple(str(c) for c in spec.numeric_constraints),
        ref_point=ref_point, extra=dict(extra or {}, n_prior=n_prior),
        archive=archive,
    )


def _cv_predictions(surrogates, archive):
    """Cross-validated objective predictions at every archive row (NaN where not fitted)."""
    n, m = len(archive), surrogates.spec.n_obj
    out = np.full((n, m), np.nan)
    good = np.flatnonzero(~archive.failed())
    fm = surrogates.f_model
    if len(good) != len(fm.X_train_):
        return out
    res = fm.cv_residuals()
    for j in range(m):
        rows = np.isfinite(fm.Y_train_[:, j])
        out[good[rows], j] = fm.Y_train_[rows, j] - res[j]
    return out
