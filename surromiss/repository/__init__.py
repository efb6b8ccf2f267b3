"""The data repository: versioned missions, sample sets, fitted models and studies.

A repository is a folder with a SQLite catalog (``catalog.sqlite``) and the files of its
items under ``doe/`` (sample sets), ``models/`` (fitted surrogates and accuracy reports)
and ``studies/`` (optimisation results). See :class:`Repository`.
"""

from surromiss.repository.catalog import Catalog
from surromiss.repository.hashing import canonical_json, content_hash, sample_id
from surromiss.repository.missions import diff_contents, flatten
from surromiss.repository.models import StoredModel
from surromiss.repository.samples import SampleSet
from surromiss.repository.store import Repository, code_version, default_root

__all__ = ["Repository", "StoredModel", "SampleSet", "Catalog", "default_root", "code_version", "content_hash",
           "canonical_json", "sample_id", "diff_contents", "flatten"]
