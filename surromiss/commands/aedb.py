"""``surromiss aedb build|info|query``: the category aerodynamic database."""

from surromiss.commands._common import print_json, print_table


def register(sub):
    p = sub.add_parser("aedb", help="regenerate, inspect or query the category aerodynamic database")
    s = p.add_subparsers(dest="aedb_command", metavar="ACTION")
    b = s.add_parser("build", help="regenerate the category tables with the panel method (a few seconds each)")
    b.add_argument("--category", action="append", choices=["WRV", "WLB", "LB"],
                   help="category to rebuild (repeatable; default all)")
    b.add_argument("--out", help="folder (default: the package's data/category_aedb)")
    b.add_argument("--json", action="store_true", help="print JSON")
    i = s.add_parser("info", help="show the manifest of the shipped tables")
    i.add_argument("--json", action="store_true", help="print JSON")
    q = s.add_parser("query", help="coefficients of a category geometry at one flight condition")
    q.add_argument("category", choices=["WRV", "WLB", "LB"])
    q.add_argument("--fineness", type=float, required=True, help="L_ref/Diam")
    q.add_argument("--aspect", type=float, default=None, help="b/c (needed for WRV and WLB, ignored for LB)")
    q.add_argument("--mach", type=float, required=True)
    q.add_argument("--alpha", type=float, required=True, help="angle of attack [deg]")
    q.add_argument("--deflection", type=float, default=0.0, help="flap deflection [deg]")
    q.add_argument("--clamp", action="store_true",
                   help="outside the table, take its nearest edge (the row says clamped) instead of an error")
    q.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run, aedb_command=None)


def run(args):
    import json

    import numpy as np

    from surromiss.disciplines.aero import category as cat
    from surromiss.errors import ConfigError

    if args.aedb_command == "build":
        manifest = cat.build_all(args.out, args.category)
        rows = [{"category": k, "file": v["file"], "shape": "x".join(map(str, v["shape"])), "sha256": v["sha256"][:12]}
                for k, v in manifest["tables"].items() if not args.category or k in args.category]
        print_json(rows) if args.json else print_table(rows, ["category", "file", "shape", "sha256"])
        return 0
    if args.aedb_command == "info":
        path = cat._data_path() / "manifest.json"
        if not path.is_file():
            raise ConfigError(f"{path} not found; run 'surromiss aedb build'")
        manifest = json.loads(path.read_text())
        if args.json:
            print_json(manifest)
            return 0
        rows = [{"category": k, "file": v["file"], "shape": "x".join(map(str, v["shape"])),
                 "fineness": f"{v['fineness'][0]:g}-{v['fineness'][-1]:g}",
                 "b/c": f"{v['aspect'][0]:g}-{v['aspect'][-1]:g}", "mach": f"{v['mach'][0]:g}-{v['mach'][-1]:g}",
                 "alpha_deg": f"{v['alpha_deg'][0]:g}-{v['alpha_deg'][-1]:g}"} for k, v in manifest["tables"].items()]
        print_table(rows, ["category", "file", "shape", "fineness", "b/c", "mach", "alpha_deg"])
        return 0
    if args.aedb_command == "query":
        table = cat.load_category(args.category)
        aspect = _query_aspect(args, table)
        _check_query(args, table, aspect)
        (cl, cd, cm), clamped = table.coefficients(args.fineness, aspect, args.mach, np.radians(args.alpha),
                                                   np.radians(args.deflection), return_clamped=True)
        row = {"category": args.category, "fineness": args.fineness, "aspect": aspect, "mach": args.mach,
               "alpha_deg": args.alpha, "deflection_deg": args.deflection, "CL": float(cl), "CD": float(cd),
               "Cm": float(cm), "L/D": float(cl / cd), "clamped": bool(clamped)}
        print_json(row) if args.json else print_table([row], list(row))
        return 0
    raise ConfigError("surromiss aedb: expected an action: build, info or query")


def _query_aspect(args, table):
    """The b/c of a query: the given one (WRV, WLB), the table's only one (LB)."""
    from surromiss.errors import ConfigError

    if len(table.aspect) == 1:
        return float(table.aspect[0])
    if args.aspect is None:
        raise ConfigError(f"query {args.category}: --aspect (b/c) is needed; the table has "
                          f"b/c from {table.aspect[0]:g} to {table.aspect[-1]:g}")
    return args.aspect


def _check_query(args, table, aspect):
    """Refuse a non-finite value, and one outside the table unless ``--clamp`` (no silent extrapolation)."""
    import numpy as np

    from surromiss.errors import ConfigError

    checks = (("--fineness", args.fineness, table.fineness, 1.0, ""), ("--aspect", aspect, table.aspect, 1.0, ""),
              ("--mach", args.mach, table.mach, 1.0, ""), ("--alpha", args.alpha, table.alpha, 180 / np.pi, " deg"),
              ("--deflection", args.deflection, table.deflection, 180 / np.pi, " deg"))
    for flag, value, axis, to_user, unit in checks:
        lo, hi = float(np.min(axis)) * to_user, float(np.max(axis)) * to_user
        if not np.isfinite(value):
            raise ConfigError(f"query: {flag} must be a finite number, got {value!r}")
        if not args.clamp and not lo - 1e-9 * max(1.0, abs(lo)) <= value <= hi + 1e-9 * max(1.0, abs(hi)):
            raise ConfigError(f"query: {flag} {value:g}{unit} is outside the {args.category} table "
                              f"(from {lo:g} to {hi:g}{unit}); --clamp takes its nearest edge")
