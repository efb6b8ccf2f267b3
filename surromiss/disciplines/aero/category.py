"""The category aerodynamic database (the paper's Fig. 5).

For each vehicle category the panel method is run over a grid of geometries (fineness ratio
L_ref/Diam x wing aspect ratio b/c; the other shape constants are the category's, see
:data:`~surromiss.disciplines.aero.geometry.CATEGORY_SHAPES`) and of flight conditions
(Mach x alpha x deflection). The 5-D tables are shipped in ``surromiss/data/category_aedb/``
(``<category>.npz`` plus ``manifest.json``) and evaluated by interpolation, at no extra cost;
``surromiss aedb build`` regenerates them.

Coefficients are stored normalised by each geometry's planform area and length, with Cm
about ``x = moment_reference_ratio * L_ref`` (the category's nominal centre of gravity: the
paper makes the centre of gravity and the moment reference coincide). The wing size is set
by the category's ``span_over_length`` (b/L) and b/c, which gives the chord. Skin friction
is evaluated at the nominal length ``NOMINAL_LENGTH``.
"""

from __future__ import annotations

import hashlib
import json
import logging
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

from surromiss.disciplines.aero.database import INTERPOLATION, SURFACE, AeroDatabase
from surromiss.disciplines.aero.geometry import CATEGORY_SHAPES, build_mesh, shape_for
from surromiss.disciplines.aero.interp import GridInterpolator
from surromiss.disciplines.aero.panel import PanelMethod
from surromiss.errors import ConfigError

log = logging.getLogger(__name__)

__all__ = ["CategoryTable", "generate", "build_all", "load_category", "CATEGORY_GRIDS", "DATA_DIR"]

FORMAT_VERSION = 1
NOMINAL_LENGTH = 20.0  # m, the length at which the tables are generated (friction Reynolds number only)

#: Geometry grids per category: fineness L_ref/Diam and b/c (LB: no wing, one b/c value).
CATEGORY_GRIDS = {
    "WRV": {"fineness": [3.0, 4.0, 5.0, 6.0, 7.0, 8.0], "aspect": [1.0, 1.5, 2.0, 2.5, 3.0, 4.0]},
    "WLB": {"fineness": [2.5, 3.0, 3.5, 4.0, 5.0, 6.0], "aspect": [1.0, 1.5, 2.0, 3.0, 4.0]},
    "LB": {"fineness": [1.8, 2.2, 2.6, 3.0, 3.5, 4.0, 5.0], "aspect": [0.0]},
}
#: Flight-condition grid of the shipped tables.
MACH_GRID = [1.5, 2.0, 3.0, 4.0, 5.0, 7.0, 10.0, 15.0, 20.0, 25.0]
ALPHA_GRID_DEG = list(np.arange(0.0, 50.01, 2.5))
DEFLECTION_GRID_DEG = [-30.0, -20.0, -10.0, 0.0, 10.0, 20.0, 30.0, 40.0]
#: Nominal centre of gravity (= moment reference) per category, fraction of L_ref from the nose:
#: the centre of pressure of the baseline geometry at Mach 5, alpha 30 deg, zero deflection
#: (the vehicle then trims near alpha 30 deg with the flap neutral).
MOMENT_REFERENCE_RATIO = {"WRV": 0.673, "WLB": 0.56, "LB": 0.524}

DATA_DIR = "category_aedb"


def _data_path() -> Path:
    return Path(str(resources.files("surromiss") / "data" / DATA_DIR))


@dataclass
class CategoryTable:
    """5-D table of one category: axes (fineness, aspect, mach, alpha, deflection).

    Attributes
    ----------
    CL, CD, Cm : arrays (nF, nB, nM, nA, nD)
        Normalised by the planform area and L_ref of each geometry.
    planform_ratio, volume_ratio, wetted_ratio : arrays (nF, nB)
        Planform area / L^2, volume / L^3, wetted area / L^2 of each geometry.
    """

    category: str
    fineness: np.ndarray
    aspect: np.ndarray
    mach: np.ndarray
    alpha: np.ndarray
    deflection: np.ndarray
    CL: np.ndarray
    CD: np.ndarray
    Cm: np.ndarray
    planform_ratio: np.ndarray
    volume_ratio: np.ndarray
    wetted_ratio: np.ndarray
    moment_reference_ratio: float
    settings: dict = field(default_factory=dict)

    def __post_init__(self):
        axes = (self.fineness, self.aspect, self.mach, self.alpha, self.deflection)
        # the tables are stored in single precision: gather them in single precision too
        self._interp = GridInterpolator(axes, (self.CL, self.CD, self.Cm), method="linear", dtype=np.float32)
        self._geom = GridInterpolator(axes[:2], (self.planform_ratio, self.volume_ratio, self.wetted_ratio))

    @property
    def axes(self):
        return self.fineness, self.aspect, self.mach, self.alpha, self.deflection

    def coefficients(self, fineness, aspect, mach, alpha, deflection=0.0, *, return_clamped=False):
        """``(CL, CD, Cm)`` at broadcast 5-D points (linear, clamped; planform-normalised)."""
        return self._interp(fineness, aspect, mach, alpha, deflection, return_clamped=return_clamped)

    def geometry_ratios(self, fineness, aspect):
        """``(planform / L^2, volume / L^3, wetted / L^2)`` of the category's geometry."""
        return tuple(float(v) for v in self._geom(fineness, aspect))

    def in_range(self, fineness, aspect) -> bool:
        _, flag = self._geom.clamp([np.asarray(fineness, float), np.asarray(aspect, float)])
        return not bool(np.any(flag))

    def database(self, fineness, aspect, *, length, reference_area=None, interpolation=INTERPOLATION,
                 surface=SURFACE) -> AeroDatabase:
        """The :class:`AeroDatabase` of one geometry, on the table's flight grid.

        ``reference_area`` (default: the geometry's planform area ``planform_ratio * L^2``)
        rescales the coefficients; Cm is about ``moment_reference_ratio * length``.
        """
        f, b = float(fineness), float(aspect)
        M, A, D = np.meshgrid(self.mach, self.alpha, self.deflection, indexing="ij")
        cl, cd, cm = self.coefficients(f, b, M, A, D)
        planform = self.geometry_ratios(f, b)[0] * length * length
        s_ref = float(reference_area) if reference_area is not None else planform
        k = planform / s_ref
        return AeroDatabase(self.mach, self.alpha, self.deflection, cl * k, cd * k, cm * k, reference_area=s_ref,
                            reference_length=float(length), moment_reference_x=self.moment_reference_ratio * length,
                            interpolation=interpolation, surface=surface,
                            source=f"category database {self.category} (L/D {f:g}, b/c {b:g})")

    # ------------------------------------------------------------------ storage
    def save(self, folder) -> Path:
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"{self.category}.npz"
        tmp = folder / f".{self.category}.tmp.npz"
        np.savez_compressed(tmp, fineness=self.fineness, aspect=self.aspect, mach=self.mach, alpha=self.alpha,
                            deflection=self.deflection, CL=self.CL.astype(np.float32), CD=self.CD.astype(np.float32),
                            Cm=self.Cm.astype(np.float32), planform_ratio=self.planform_ratio,
                            volume_ratio=self.volume_ratio, wetted_ratio=self.wetted_ratio,
                            moment_reference_ratio=np.float64(self.moment_reference_ratio))
        tmp.replace(path)
        return path

    @classmethod
    def load(cls, path, category=None) -> "CategoryTable":
        path = Path(path)
        try:
            z = np.load(path, allow_pickle=False)
        except OSError as exc:
            raise ConfigError(f"category database {path} cannot be read ({exc}); run 'surromiss aedb build'") from None
        arrays = {k: z[k] for k in z.files}
        return cls(category or path.stem, arrays["fineness"], arrays["aspect"], arrays["mach"], arrays["alpha"],
                   arrays["deflection"], arrays["CL"].astype(float), arrays["CD"].astype(float),
                   arrays["Cm"].astype(float), arrays["planform_ratio"], arrays["volume_ratio"],
                   arrays["wetted_ratio"], float(arrays["moment_reference_ratio"]))


def geometry_of(category: str, fineness: float, aspect: float, length: float = NOMINAL_LENGTH):
    """The :class:`VehicleShape` of the category at (fineness, b/c) and ``length``."""
    consts = CATEGORY_SHAPES[category]
    diameter = length / fineness
    span = consts["span_over_length"] * length
    chord = span / aspect if aspect > 0 else 0.0
    if category != "LB":
        span = max(span, 1.05 * diameter)  # the wing must stick out of the body
        chord = span / aspect
    return shape_for(category, length, diameter, span if category != "LB" else None,
                     chord if category != "LB" else None)


def generate(category: str, *, panel: PanelMethod | None = None, fineness=None, aspect=None, mach=None,
             alpha_deg=None, deflection_deg=None) -> CategoryTable:
    """Run the panel method over the category's geometry grid (defaults: the shipped grids)."""
    if category not in CATEGORY_GRIDS:
        raise ConfigError(f"vehicle category must be one of {', '.join(CATEGORY_GRIDS)}, got {category!r}")
    panel = panel or PanelMethod()
    grid = CATEGORY_GRIDS[category]
    F = np.asarray(fineness if fineness is not None else grid["fineness"], dtype=float)
    B = np.asarray(aspect if aspect is not None else grid["aspect"], dtype=float)
    M = np.asarray(mach if mach is not None else MACH_GRID, dtype=float)
    A = np.radians(np.asarray(alpha_deg if alpha_deg is not None else ALPHA_GRID_DEG, dtype=float))
    D = np.radians(np.asarray(deflection_deg if deflection_deg is not None else DEFLECTION_GRID_DEG, dtype=float))
    L = NOMINAL_LENGTH
    xr = MOMENT_REFERENCE_RATIO[category] * L
    shape5 = (F.size, B.size, M.size, A.size, D.size)
    CL, CD, Cm = np.empty(shape5), np.empty(shape5), np.empty(shape5)
    ratios = np.empty((3, F.size, B.size))
    for i, f in enumerate(F):
        for j, b in enumerate(B):
            mesh = build_mesh(geometry_of(category, f, b, L))
            CL[i, j], CD[i, j], Cm[i, j] = panel.coefficients(mesh, M, A, D, reference_area=mesh.planform_area,
                                                              reference_length=L, moment_reference=(xr, 0.0))
            ratios[:, i, j] = mesh.planform_area / L ** 2, mesh.volume / L ** 3, mesh.wetted_area / L ** 2
    settings = {"gamma": panel.gamma, "leeward": panel.leeward, "friction": panel.friction,
                "wall_temperature": panel.wall_temperature,
                "friction_dynamic_pressure": panel.friction_dynamic_pressure, "nominal_length": L}
    return CategoryTable(category, F, B, M, A, D, CL, CD, Cm, ratios[0], ratios[1], ratios[2],
                         MOMENT_REFERENCE_RATIO[category], settings)


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def build_all(folder=None, categories=None, *, panel: PanelMethod | None = None) -> dict:
    """Generate and write the tables of ``categories`` (default all) and the manifest; return it."""
    from surromiss import __version__

    folder = Path(folder) if folder is not None else _data_path()
    categories = list(categories or CATEGORY_GRIDS)
    manifest_path = folder / "manifest.json"
    manifest = json.loads(manifest_path.read_text()) if manifest_path.is_file() else {"tables": {}}
    manifest.update({"format_version": FORMAT_VERSION, "generator": "surromiss.disciplines.aero.category",
                     "code_version": __version__,
                     "description": "panel-method coefficients over (fineness, b/c, Mach, alpha, deflection); "
                                    "CL, CD, Cm normalised by planform area and L_ref; Cm about "
                                    "moment_reference_ratio * L_ref; angles in rad in the files"})
    for cat in categories:
        table = generate(cat, panel=panel)
        path = table.save(folder)
        manifest["tables"][cat] = {
            "file": path.name, "sha256": _sha256(path), "shape": list(table.CL.shape),
            "fineness": table.fineness.tolist(), "aspect": table.aspect.tolist(), "mach": table.mach.tolist(),
            "alpha_deg": np.degrees(table.alpha).round(6).tolist(),
            "deflection_deg": np.degrees(table.deflection).round(6).tolist(),
            "moment_reference_ratio": table.moment_reference_ratio, "panel_method": table.settings,
            "shape_constants": {k: float(v) for k, v in CATEGORY_SHAPES[cat].items()},
        }
        log.info("category %s: %s written", cat, path)
    tmp = folder / ".manifest.tmp"
    tmp.write_text(json.dumps(manifest, indent=2) + "\n")
    tmp.replace(manifest_path)
    load_category.cache_clear()
    return manifest


@lru_cache(maxsize=8)
def load_category(category: str, folder: str | None = None) -> CategoryTable:
    """The shipped (or ``folder``'s) table of ``category``, checked against the manifest."""
    if category not in CATEGORY_GRIDS:
        raise ConfigError(f"vehicle category must be one of {', '.join(CATEGORY_GRIDS)}, got {category!r}")
    base = Path(folder) if folder else _data_path()
    manifest_path = base / "manifest.json"
    if not manifest_path.is_file():
        raise ConfigError(f"no category database in {base} (manifest.json missing); run 'surromiss aedb build'")
    entry = json.loads(manifest_path.read_text()).get("tables", {}).get(category)
    if entry is None:
        raise ConfigError(f"the category database in {base} has no table for {category}; run 'surromiss aedb build'")
    path = base / entry["file"]
    if not path.is_file() or _sha256(path) != entry["sha256"]:
        raise ConfigError(f"{path} is missing or does not match its manifest; run 'surromiss aedb build'")
    return CategoryTable.load(path, category)
