"""The repository: SQLite catalog plus files under ``doe/``, ``models/`` and ``studies/``."""

from __future__ import annotations

import hashlib
import json
import logging
import os
import shutil
import tempfile
from pathlib import Path

from surromiss.errors import ConfigError, StoreError
from surromiss.repository.catalog import Catalog, utc_now
from surromiss.repository.files import atomic_write_bytes, atomic_write_json, fsync_dir, read_json
from surromiss.repository.hashing import canonical, content_hash, file_sha256
from surromiss.repository.missions import diff_contents, mission_content, write_mission_files
from surromiss.repository.samples import SampleSet

log = logging.getLogger(__name__)

__all__ = ["Repository", "default_root", "code_version", "ARTIFACT_FORMAT"]

ARTIFACT_FORMAT = "surromiss-artifact"
_ARTIFACT_DIRS = {"model": "models", "study": "studies"}
_CHAIN = ("mission", "sample_set", "model", "study")
ENV_VAR = "SURROMISS_REPO"


def default_root() -> Path:
    """``$SURROMISS_REPO`` if set, else the current directory."""
    env = os.environ.get(ENV_VAR)
    return Path(env) if env else Path.cwd()


def is_repository(root) -> bool:
    """Whether folder ``root`` holds a repository (its ``catalog.sqlite``)."""
    return (Path(root) / "catalog.sqlite").is_file()


def existing_root(root=None) -> Path | None:
    """The repository a command reads from: ``root`` when given, else :func:`default_root` if it
    holds a repository, else None."""
    if root is not None:
        return Path(root)
    return default_root() if is_repository(default_root()) else None


def code_version() -> str:
    from surromiss import __version__

    return __version__


class Repository:
    """A surromiss repository rooted at ``root``.

    Parameters
    ----------
    root : path-like or None
        Folder holding ``catalog.sqlite``, ``doe/``, ``models/`` and ``studies/``; None is
        :func:`default_root` (``$SURROMISS_REPO`` or the current directory).
    readonly : bool, default False
        Open for reading only: the repository must exist, nothing is created or written (it may
        sit on a read-only file system), and every write raises :class:`StoreError`.

    Notes
    -----
    Items are content-addressed (ids are hashes of what defines them), linked to what they
    came from, written atomically, and never overwritten silently. Several processes may
    write into one repository at once.
    """

    def __init__(self, root=None, readonly=False):
        self.root = Path(root) if root is not None else default_root()
        if self.root.exists() and not self.root.is_dir():
            raise StoreError(f"{self.root} is not a folder")
        self.readonly = bool(readonly)
        self.catalog = Catalog(self.root / "catalog.sqlite", readonly=self.readonly)

    def __repr__(self):
        return f"Repository({str(self.root)!r})"

    def close(self):
        self.catalog.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    # -- missions ------------------------------------------------------------------------
    def save_mission(self, spec, name=None, note=None) -> dict:
        """Save a mission; a new version only if its validated content changed.

        Parameters
        ----------
        spec : MissionSpec or dict
            A validated spec (``.name``, ``.to_dict()``) or its content.
        name : str, optional
            Overrides ``spec.name``.

        Returns
        -------
        dict
            ``name``, ``version``, ``id``, ``created`` and ``new`` (False if the content
            was already the latest version).
        """
        name, content = mission_content(spec, name)
        item_id = content_hash({"kind": "mission", "name": name, "content": content})
        with self.catalog.transaction() as conn:
            row = conn.execute("SELECT version, item_id, created FROM mission_versions WHERE name = ? "
                               "ORDER BY version DESC LIMIT 1", (name,)).fetchone()
            if row is not None and row["item_id"] == item_id:
                return {"name": name, "version": row["version"], "id": item_id,
                        "created": row["created"], "new": False}
            version = 1 if row is None else row["version"] + 1
            parents = [] if row is None else [(row["item_id"], "previous_version")]
            self.catalog.insert_item(conn, id=item_id, kind="mission", name=name,
                                     code_version=code_version(), content=content,
                                     meta={"first_version": version}, parents=parents)
            created = utc_now()
            conn.execute("INSERT INTO mission_versions VALUES (?, ?, ?, ?, ?)",
                         (name, version, item_id, created, note))
        write_mission_files(self.root, item_id, name, content, version, created, note)
        return {"name": name, "version": version, "id": item_id, "created": created, "new": True}

    def mission_log(self, name) -> list[dict]:
        """Versions of mission ``name``, oldest first."""
        rows = self.catalog.query("SELECT name, version, item_id AS id, created, note FROM "
                                  "mission_versions WHERE name = ? ORDER BY version", (name,))
        if not rows:
            known = [r["name"] for r in self.catalog.query(
                "SELECT DISTINCT name FROM mission_versions ORDER BY name")]
            hint = f"; known: {', '.join(known)}" if known else "; the repository has none"
            raise StoreError(f"no mission named {name!r} in {self.root}{hint}")
        return rows

    def mission(self, name, version=None) -> dict:
        """One version (None: the latest) with its ``content``."""
        log_rows = self.mission_log(name)
        if version is None:
            row = log_rows[-1]
        else:
            match = [r for r in log_rows if r["version"] == int(version)]
            if not match:
                raise StoreError(f"mission {name!r} has no version {version} "
                                 f"(versions 1..{log_rows[-1]['version']})")
            row = match[0]
        item = self.catalog.get_item(row["id"])
        return dict(row, content=item["content"])

    def mission_diff(self, name, v1, v2) -> list[dict]:
        """Parameter-by-parameter differences between two versions of a mission."""
        return diff_contents(self.mission(name, v1)["content"], self.mission(name, v2)["content"])

    # -- generic items ---------------------------------------------------------------------
    def show(self, ref) -> dict:
        """An item by id (or unique prefix) with its parents and children."""
        item = self.catalog.resolve(ref)
        parents, children = self.catalog.links_of(item["id"])
        item["parents"], item["children"] = parents, children
        if item["kind"] == "mission":
            item["versions"] = self.catalog.query(
                "SELECT version FROM mission_versions WHERE item_id = ? ORDER BY version",
                (item["id"],))
        return item

    def lineage(self, ref) -> list[dict]:
        """The chain of ids of an item, oldest first: mission version -> sample set -> model -> study.

        Walks the catalog's parent links (not earlier mission versions); the first ancestor of each
        kind is kept. Each entry: ``kind``, ``id``, ``name``, ``created`` and ``what`` (a short
        description: mission version, plan, family and CV scheme...).
        """
        start = self.catalog.resolve(ref)
        found, queue, seen = {}, [start], {start["id"]}
        while queue:
            item = queue.pop(0)
            found.setdefault(item["kind"], item)
            for link in self.catalog.links_of(item["id"])[0]:
                if link["relation"] == "previous_version" or link["id"] in seen:
                    continue
                seen.add(link["id"])
                parent = self.catalog.get_item(link["id"])
                if parent is not None:
                    queue.append(parent)
        return [{"kind": k, "id": found[k]["id"], "name": found[k].get("name"), "created": found[k].get("created"),
                 "what": self._describe(found[k])} for k in _CHAIN if k in found]

    def _describe(self, item) -> str:
        meta = item.get("meta") or {}
        if item["kind"] == "mission":
            rows = self.catalog.query("SELECT version FROM mission_versions WHERE item_id = ? ORDER BY version",
                                      (item["id"],))
            return f"{item.get('name')} " + ", ".join(f"v{r['version']}" for r in rows)
        if item["kind"] == "sample_set":
            plan = meta.get("plan")
            plan = plan.get("name") if isinstance(plan, dict) else plan
            return f"{plan} n={meta.get('n')} seed={meta.get('seed')} ({item.get('status')})"
        if item["kind"] == "model":
            cv = f", {meta['cv']} CV" if meta.get("cv") else ""
            return f"{meta.get('family', item.get('name'))}{cv}"
        return str(meta.get("study") or item.get("name") or "")

    def items(self, kind=None) -> list[dict]:
        return self.catalog.items(kind)

    # -- sample sets -------------------------------------------------------------------
    def sample_set_path(self, set_id) -> Path:
        return self.root / "doe" / set_id

    def create_sample_set(self, manifest: dict, design, parents=()) -> SampleSet:
        """Create (or reopen, if its definition is already there) a sample set."""
        set_id = manifest["id"]
        path = self.sample_set_path(set_id)
        ss = SampleSet.create(path, manifest, design)
        with self.catalog.transaction() as conn:
            self.catalog.insert_item(conn, id=set_id, kind="sample_set", name=manifest.get("name"),
                                     path=path.relative_to(self.root), status="running",
                                     code_version=manifest.get("code_version"),
                                     meta={k: manifest.get(k) for k in ("plan", "n", "seed")},
                                     parents=[(p, "source") for p in parents])
        return ss

    def sample_set(self, ref) -> SampleSet:
        """Open a sample set by id (or unique prefix)."""
        item = self.catalog.resolve(ref)
        if item["kind"] != "sample_set":
            raise StoreError(f"item {item['id']} is a {item['kind']}, not a sample set")
        return SampleSet.open(self.root / item["path"])

    def set_status(self, item_id, status, **meta) -> None:
        with self.catalog.transaction() as conn:
            row = conn.execute("SELECT meta FROM items WHERE id = ?", (item_id,)).fetchone()
            if row is None:
                raise StoreError(f"no item with id {item_id!r}")
            merged = dict(json.loads(row["meta"] or "{}"), **meta)
            conn.execute("UPDATE items SET status = ?, meta = ? WHERE id = ?",
                         (status, json.dumps(merged, sort_keys=True), item_id))

    # -- models and studies ------------------------------------------------------------
    def save_artifact(self, kind, name, files: dict, meta=None, parents=(), run_info=None) -> dict:
        """Save a fitted model (``kind="model"``) or a study/optimisation result (``"study"``).

        Parameters
        ----------
        files : dict
            ``{file name: bytes or path}`` (e.g. ``{"model.npz": ..., "accuracy.json": ...}``).
        meta : dict, optional
            JSON-able description (family, hyper-parameters, accuracy summary...).
        parents : iterable of str
            Ids of the items it came from (sample sets, missions, models).
        run_info : dict, optional
            JSON-able facts of the run that made it (timings) kept in the manifest but, like the
            code version, not part of the id: the first save's values stay.

        Returns
        -------
        dict
            ``id``, ``path`` and ``new``. The id hashes the kind, name, meta and the
            sha256 of every file: saving the same thing twice is a no-op.
        """
        if kind not in _ARTIFACT_DIRS:
            raise ConfigError(f"The artifact kind must be one of {', '.join(_ARTIFACT_DIRS)}, "
                              f"got {kind!r}.")
        if not files:
            raise ConfigError("An artifact needs at least one file.")
        blobs = {}
        for fname, data in files.items():
            if not isinstance(fname, str) or "/" in fname or fname.startswith(".") \
                    or fname == "manifest.json":
                raise ConfigError(f"Artifact file names must be plain names (not 'manifest.json'), "
                                  f"got {fname!r}.")
            blobs[fname] = data if isinstance(data, (bytes, bytearray)) else Path(data).read_bytes()
        hashes = {f: hashlib.sha256(b).hexdigest() for f, b in blobs.items()}
        parents = [str(p) for p in parents]
        for p in parents:
            self.catalog.resolve(p)  # a link to nothing is a mistake
        manifest = {"format": ARTIFACT_FORMAT, "kind": kind, "name": name, "meta": meta or {},
                    "files": hashes, "parents": sorted(parents)}
        art_id = content_hash(manifest)
        manifest.update(code_version=code_version(), run_info=canonical(run_info or {}))
        manifest["id"] = art_id
        folder = self.root / _ARTIFACT_DIRS[kind] / art_id
        new = not folder.exists()
        if new:
            folder.parent.mkdir(parents=True, exist_ok=True)
            tmp = Path(tempfile.mkdtemp(prefix=f".{art_id}.", dir=folder.parent))
            try:
                for fname, data in blobs.items():
                    atomic_write_bytes(tmp / fname, bytes(data))
                atomic_write_json(tmp / "manifest.json", manifest)
                try:
                    os.rename(tmp, folder)
                    fsync_dir(folder.parent)
                except OSError:  # another process saved the same artifact meanwhile
                    new = False
            finally:
                if tmp.exists():
                    shutil.rmtree(tmp, ignore_errors=True)
        self.load_artifact_manifest(folder, expected_id=art_id)
        with self.catalog.transaction() as conn:
            self.catalog.insert_item(conn, id=art_id, kind=kind, name=name,
                                     path=folder.relative_to(self.root), status="complete",
                                     code_version=code_version(), meta=meta or {},
                                     parents=[(p, "source") for p in parents])
        return {"id": art_id, "path": str(folder), "new": new}

    def save_model(self, model, *, cv_result=None, family=None, name=None, input_names=None,
                   output_names=None, parents=(), meta=None) -> dict:
        """Store a fitted surrogate (no pickle), with its cross-validation, linked to its sample set.

        Parameters
        ----------
        model : Surrogate
            A fitted surromiss surrogate (or :class:`~surromiss.surrogates.WeightedEnsemble`).
        cv_result : CVResult, optional
            The cross-validation of the run (:func:`~surromiss.surrogates.cross_validate_models`);
            gives the input and output names, and the CV table and residual quantiles kept.
        family : str, optional
            Which of ``cv_result``'s models this is (default: the command-line name of its class).
        name : str, optional
            Catalog name (default: the family).
        input_names, output_names : list of str, optional
            Needed without ``cv_result``.
        parents : iterable of str
            The sample set it was fitted on (its design space gives the input bounds and units).
        meta : dict, optional
            More JSON-able metadata (may not override the keys the store sets).

        Returns
        -------
        dict
            ``id``, ``path`` and ``new`` (see :meth:`save_artifact`).
        """
        from surromiss.repository.models import model_artifact

        parents = [str(p) for p in parents]
        files, info, run_info = model_artifact(self, model, cv_result=cv_result, family=family,
                                               input_names=input_names, output_names=output_names,
                                               parents=parents, meta=meta)
        return self.save_artifact("model", name or info["family"], files, info, parents, run_info=run_info)

    def load_model(self, ref):
        """A stored model by id (or unique prefix) as a :class:`~surromiss.repository.models.StoredModel`
        (the fitted surrogate, its inputs, bounds, outputs, cross-validation and parents).

        Raises
        ------
        StoreError
            Unknown id, not a model, missing or corrupt files.
        """
        from surromiss.repository.models import read_stored_model

        item = self.catalog.resolve(ref)
        if item["kind"] != "model":
            raise StoreError(f"item {item['id']} is a {item['kind']}, not a model")
        manifest, paths = self.artifact(item["id"])
        return read_stored_model(item, manifest, paths)

    def save_study(self, name, files, meta=None, parents=()) -> dict:
        """A study or optimisation result; see :meth:`save_artifact`."""
        return self.save_artifact("study", name, files, meta, parents)

    def load_artifact_manifest(self, folder, expected_id=None) -> dict:
        """Read and verify an artifact folder (every file's sha256); StoreError if corrupt."""
        folder = Path(folder)
        manifest = read_json(folder / "manifest.json", ARTIFACT_FORMAT)
        if expected_id is not None and manifest.get("id") != expected_id:
            raise StoreError(f"{folder}: manifest id {manifest.get('id')} != folder id {expected_id}")
        for fname, digest in manifest.get("files", {}).items():
            path = folder / fname
            if not path.exists():
                raise StoreError(f"{path} is missing (listed in the artifact manifest)")
            if file_sha256(path) != digest:
                raise StoreError(f"{path} is corrupt: its sha256 does not match the manifest")
        return manifest

    def artifact(self, ref) -> tuple[dict, dict]:
        """``(manifest, {file name: path})`` of a model or study, verified."""
        item = self.catalog.resolve(ref)
        if item["kind"] not in _ARTIFACT_DIRS:
            raise StoreError(f"item {item['id']} is a {item['kind']}, not a model or study")
        folder = self.root / item["path"]
        manifest = self.load_artifact_manifest(folder, expected_id=item["id"])
        return manifest, {f: folder / f for f in manifest["files"]}

    # -- checks ----------------------------------------------------------------------------
    def verify(self) -> list[dict]:
        """Check every stored item and report foreign entries: ``[{"path", "problem"}]``."""
        return self.check()["problems"]

    def check(self) -> dict:
        """Check every file of every stored item against its manifest and the catalog.

        Returns
        -------
        dict
            ``problems`` (``[{"path", "problem"}]``, empty when all is well) and ``counts``
            (items checked per kind, and the samples of the sample sets).
        """
        problems = []
        items = self.catalog.items()
        known = {r["path"] for r in items if r.get("path")}
        counts = {"mission": 0, "sample_set": 0, "model": 0, "study": 0, "samples": 0}
        counts["mission"] = sum(r["kind"] == "mission" for r in items)
        for folder in ("doe", "models", "studies"):
            base = self.root / folder
            if not base.is_dir():
                continue
            for entry in sorted(base.iterdir()):
                if entry.name.startswith("."):
                    continue
                rel = str(entry.relative_to(self.root))
                if folder == "doe" and entry.name == "README.md":
                    continue
                if rel not in known:
                    problems.append({"path": rel, "problem": "not in the catalog (foreign?)"})
                    continue
                if folder == "doe":
                    ss = SampleSet(entry)
                    found = ss.check()
                    problems += [{"path": rel, "problem": p} for p in found]
                    counts["sample_set"] += 1
                    if not found:
                        counts["samples"] += int(ss.manifest.get("n_samples") or 0)
                    continue
                try:
                    self.load_artifact_manifest(entry, expected_id=entry.name)
                except StoreError as exc:
                    problems.append({"path": rel, "problem": str(exc)})
                counts["model" if folder == "models" else "study"] += 1
        for rel in sorted(known):
            if not (self.root / rel).exists():
                problems.append({"path": rel, "problem": "in the catalog but missing on disk"})
        return {"problems": problems, "counts": counts}

    def rebuild(self) -> dict:
        """Recreate the catalogue from the stored files; the old one is kept aside, never deleted.

        See :func:`surromiss.repository.rebuild.rebuild_catalog`.
        """
        from surromiss.repository.rebuild import rebuild_catalog

        if self.readonly:
            raise StoreError(f"{self.root} was opened read-only: rebuilding writes a new catalogue")
        self.close()
        report = rebuild_catalog(self.root)
        self.catalog = Catalog(self.root / "catalog.sqlite")
        return report
