"""``surromiss sensitivity SAMPLES|MODEL``: Sobol indices and Morris screening of stored data (SALib).

``REF`` is a sample set (kriging surrogates of the chosen outputs are fitted on it) or a stored model of
``--repo``. The inputs are uniform over their bounds, except those ``--mission FILE`` declares
``uncertain``, which follow their distributions; ``--n``, ``--seed`` and ``--confidence`` default to that
file's ``configuration.uq`` values, else the declared ones.
"""

from __future__ import annotations

import sys

import numpy as np

from surromiss.commands._common import declared_default, default_help, print_json, print_table
from surromiss.errors import ConfigError, StoreError


def register(subparsers):
    p = subparsers.add_parser(
        "sensitivity", help="Sobol indices (with bootstrap intervals) and Morris screening of a sample set or model",
        description="Global sensitivity of the outputs of a stored sample set (through kriging surrogates fitted "
                    "on it) or of a stored model, with SALib.")
    p.add_argument("ref", metavar="SAMPLES|MODEL", help="id (or unique prefix) of a sample set or a model in --repo")
    p.add_argument("--repo", default=None, metavar="DIR",
                   help="repository folder (default: $SURROMISS_REPO or the current directory)")
    p.add_argument("--outputs", nargs="+", default=None, metavar="NAME",
                   help="outputs to analyse (default: the model's, or the sample set's figures of merit)")
    p.add_argument("--mission", default=None, metavar="FILE",
                   help="mission file whose uncertain parameters give the distributions of those inputs")
    p.add_argument("--n", type=int, default=None, help=default_help("SALib base sample (n * (d + 2) evaluations)",
                                                                    "configuration.uq.sobol_n"))
    p.add_argument("--trajectories", type=int, default=50, help="Morris trajectories (default 50; 0: no Morris)")
    p.add_argument("--seed", type=int, default=None, help=default_help("seed", "configuration.uq.seed"))
    p.add_argument("--confidence", type=float, default=None, help=default_help("level of the bootstrap intervals",
                                                                               "configuration.uq.confidence"))
    p.add_argument("--report", default=None, metavar="HTML", help="write the HTML report (bar chart) there")
    p.add_argument("--no-progress", action="store_true", help="no progress lines")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=run)


def _distributions(names, lower, upper, spec):
    from surromiss.uq import Distribution

    given = {p.path: p.distribution for p in spec.uncertain_parameters} if spec is not None else {}
    if lower is None or upper is None:
        raise ConfigError("the inputs' bounds are unknown (the model's sample set gives none)")
    return {n: given.get(n) or Distribution("uniform", lower=float(a), upper=float(b), key=n)
            for n, a, b in zip(names, lower, upper)}


def _from_model(stored, outputs):
    names = list(stored.output_names)
    want = outputs or names
    bad = [o for o in want if o not in names]
    if bad:
        raise ConfigError(f"the model has no output {bad[0]!r}; it has {', '.join(names)}")
    cols = [names.index(o) for o in want]

    def predict(X):
        Y = np.asarray(stored.model.predict(X), dtype=float).reshape(len(X), -1)
        return {o: Y[:, j] for o, j in zip(want, cols)}

    return predict, list(stored.input_names), stored.lower, stored.upper


def _from_samples(ss, outputs, seed):
    from surromiss.optimize.mapping import OutputModels
    from surromiss.pipeline import choose_columns
    from surromiss.surrogates._base import limit_threads
    from surromiss.design_space import DesignSpace

    df = ss.frame(include_failed=False)
    inputs, outs, _ = choose_columns(df, ss.manifest, outputs=outputs)
    space = ss.manifest.get("design_space")
    space = DesignSpace.from_dict(space) if space else DesignSpace(inputs, df[inputs].min(), df[inputs].max())
    X = df[list(space.names)].to_numpy(dtype=float)
    values = {o: df[o].to_numpy(dtype=float) for o in outs}
    with limit_threads(1):
        models = OutputModels(space, outs, random_state=seed).fit(X, values, np.ones(len(X), dtype=bool))
    lost = [o for o in outs if o not in models.names]
    if lost:
        raise ConfigError(f"too few finite values of {lost[0]!r} in the sample set to fit a surrogate")
    return (lambda Z: {k: v for k, v in models.predict(Z).items() if k in outs}), list(space.names), \
        space.lower, space.upper


def run(args) -> int:
    from surromiss.pipeline import ConsoleProgress
    from surromiss.repository import Repository
    from surromiss.uq.sensitivity import morris_screening, sobol_indices

    spec = None
    if args.mission:
        from surromiss.mission import load_mission

        spec = load_mission(args.mission)
    for key, option in (("sobol_n", "n"), ("seed", "seed"), ("confidence", "confidence")):
        if getattr(args, option) is None:  # the --mission file's configuration.uq value, else the declared one
            value = spec.nominal().get(f"configuration.uq.{key}") if spec is not None else None
            setattr(args, option, declared_default(f"configuration.uq.{key}") if value is None else value)
    if args.n < 2:
        raise ConfigError(f"--n must be >= 2, got {args.n}")
    if isinstance(args.seed, bool) or not isinstance(args.seed, int) or args.seed < 0:
        raise ConfigError(f"--seed must be an int >= 0, got {args.seed!r}")
    if args.trajectories < 0 or args.trajectories == 1:
        raise ConfigError(f"--trajectories must be 0 or >= 2, got {args.trajectories}")
    if not 0 < args.confidence < 1:
        raise ConfigError(f"--confidence must be in (0, 1), got {args.confidence}")
    progress = ConsoleProgress("sensitivity", 3 if args.trajectories else 2,
                               enabled=not (args.no_progress or args.json))
    with Repository(args.repo) as repo:
        try:
            item = repo.catalog.resolve(args.ref)
        except StoreError as exc:
            raise ConfigError(f"{args.ref}: {exc}") from None
        if item["kind"] == "model":
            progress.step(f"model {item['id']}")
            predict, names, lower, upper = _from_model(repo.load_model(item["id"]), args.outputs)
        elif item["kind"] == "sample_set":
            progress.step(f"kriging fitted on sample set {item['id']}")
            predict, names, lower, upper = _from_samples(repo.sample_set(item["id"]), args.outputs, args.seed)
        else:
            raise ConfigError(f"{args.ref} is a {item['kind']}; expected a sample set or a model")
    dists = _distributions(names, lower, upper, spec)
    progress.step(f"Sobol indices: {args.n * (len(names) + 2)} evaluations")
    sobol = sobol_indices(predict, dists, n=args.n, seed=args.seed, conf_level=args.confidence)
    morris = None
    if args.trajectories:
        progress.step(f"Morris screening: {args.trajectories * (len(names) + 1)} evaluations")
        morris = morris_screening(predict, dists, trajectories=args.trajectories, seed=args.seed,
                                  conf_level=args.confidence)
    out = {"ref": item["id"], "kind": item["kind"], "inputs": names,
           "distributions": {n: d.describe() for n, d in dists.items()}, "sobol": sobol, "morris": morris}
    if args.report:
        from surromiss.report.html import HTMLReport
        from surromiss.report.uq import sensitivity_section

        page = HTMLReport(f"sensitivity of {item['kind']} {item['id']}", "Sobol indices and Morris screening")
        sensitivity_section(page, sobol, morris)
        out["report"] = str(page.write(args.report))
    if args.json:
        print_json(out)
        return 0
    for o, s in sobol["indices"].items():
        print(f"Sobol indices of {o}")
        if "error" in s:
            print(f"  not computed: {s['error']}")
            continue
        print_table([{"input": n, "S1": a, "S1 conf": b, "ST": c, "ST conf": d}
                     for n, a, b, c, d in zip(names, s["S1"], s["S1_conf"], s["ST"], s["ST_conf"])],
                    ["input", "S1", "S1 conf", "ST", "ST conf"])
    if args.report:
        print(f"report: {out['report']}", file=sys.stderr)
    return 0
