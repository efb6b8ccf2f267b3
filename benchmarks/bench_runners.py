"""Runner throughput and overhead: serial vs local processes vs Dask, against stdlib/joblib.

Usage::

    .venv/bin/python benchmarks/bench_runners.py [--n 20] [--seconds 0.2] [--repeats 2] [--mda]

Throughput is measured on CPU-bound samples (``CpuBurn``: ~0.2 s of element-wise numpy,
single-threaded like the MDA's trajectory integrations), or with ``--mda`` on the HORUS-2B MDA (``surromiss.mda.build_mda`` on
``examples/horus2b.toml``, design points from an LHS). Pools are warm (started and used once
before timing); the cold start of each is reported apart. Overhead per sample is the wall
time per item of a function that does nothing (``square``) over many items. The peers, in
the same run: ``concurrent.futures.ProcessPoolExecutor`` and ``joblib.Parallel`` (loky).
Results: printed, and written to ``benchmarks/results/runners.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from surromiss.evaluate import DaskRunner, ProcessRunner, SerialRunner, run_doe  # noqa: E402
from surromiss.evaluate.calls import DesignCall  # noqa: E402
from surromiss.evaluate.toys import CpuBurn, square  # noqa: E402
from surromiss.sampling import sample  # noqa: E402


def _items_standin(n, seconds):
    f = CpuBurn(seconds)
    names = [f"x{i}" for i in range(4)]
    x = sample("lhs", [[0.0, 1.0]] * 4, n, seed=0)
    return DesignCall(f, names, True), [{"x": list(map(float, r)), "case": 0} for r in x], \
        {"kind": "CpuBurn stand-in (element-wise numpy)", "seconds_target": seconds, "steps": f.steps}


def _items_mda(n):
    import surromiss
    from surromiss.mda import build_mda

    spec = surromiss.load_mission(ROOT / "examples" / "horus2b.toml")
    mda = build_mda(spec, cache_size=0)  # every call a true evaluation (no in-process cache)
    space = spec.design_space
    x = sample("lhs", space.bounds, n, seed=0)
    return DesignCall(mda.evaluate, space.names, True), \
        [{"x": list(map(float, r)), "case": 0} for r in x], {"kind": "HORUS-2B MDA"}


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def _best(fn, repeats):
    return min(_timed(fn)[0] for _ in range(repeats))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=12, help="samples per throughput run")
    ap.add_argument("--seconds", type=float, default=0.2, help="seconds per stand-in sample")
    ap.add_argument("--repeats", type=int, default=5, help="interleaved rounds")
    ap.add_argument("--overhead-items", type=int, default=1000)
    ap.add_argument("--mda", action="store_true", help="use the real HORUS-2B MDA")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "runners.json"))
    args = ap.parse_args(argv)

    call, items, what = _items_mda(args.n) if args.mda else _items_standin(args.n, args.seconds)
    n = len(items)
    res = {"what": what, "n_samples": n, "repeats": args.repeats, "cores": os.cpu_count(),
           "load_avg_start": os.getloadavg(), "python": platform.python_version(),
           "throughput": {}, "cold_start_s": {}, "overhead_ms_per_sample": {}}

    serial = SerialRunner()
    serial(call, items[:1])  # warm caches/imports
    pr = ProcessRunner(n_workers=2)
    res["cold_start_s"]["ProcessRunner"] = _timed(lambda: pr(square, range(2)))[0]
    pr(call, items[:2])
    dr = DaskRunner(n_workers=2)
    res["cold_start_s"]["DaskRunner"] = _timed(lambda: dr(square, range(2)))[0]
    dr(call, items[:2])
    ppe = ProcessPoolExecutor(max_workers=2)
    res["cold_start_s"]["ProcessPoolExecutor"] = _timed(lambda: list(ppe.map(square, range(2))))[0]
    list(ppe.map(call, items[:2]))
    contenders = {"serial": lambda: serial(call, items),
                  "ProcessRunner": lambda: pr(call, items),
                  "DaskRunner": lambda: dr(call, items),
                  "ProcessPoolExecutor": lambda: list(ppe.map(call, items))}
    try:
        from joblib import Parallel, delayed

        par = Parallel(n_jobs=2, backend="loky")
        res["cold_start_s"]["joblib"] = _timed(lambda: par(delayed(square)(i) for i in range(2)))[0]
        contenders["joblib"] = lambda: par(delayed(call)(it) for it in items)
    except ImportError:
        pass
    # interleaved rounds: each round times every contender once, so that the load from other
    # users of the machine hits all of them alike; speed-ups are per-round ratios (median)
    times = {k: [] for k in contenders}
    order = list(contenders)
    rng = np.random.default_rng(0)
    for _ in range(args.repeats):
        rng.shuffle(order)  # no contender always runs first or last in a round
        for k in order:
            times[k].append(_timed(contenders[k])[0])
    ppe.shutdown()
    res["wall_s"] = times
    res["throughput"] = {k: n / min(v) for k, v in times.items()}
    res["speedup_vs_serial"] = {k: float(np.median(np.array(times["serial"]) / np.array(v)))
                                for k, v in times.items()}
    res["ratio_vs_peers"] = {
        "ProcessRunner/ProcessPoolExecutor": res["throughput"]["ProcessRunner"] / res["throughput"]["ProcessPoolExecutor"],
        "DaskRunner/ProcessPoolExecutor": res["throughput"]["DaskRunner"] / res["throughput"]["ProcessPoolExecutor"],
    }
    if "joblib" in times:
        res["ratio_vs_peers"]["ProcessRunner/joblib"] = res["throughput"]["ProcessRunner"] / res["throughput"]["joblib"]

    # overhead per sample: a function that does nothing
    m = args.overhead_items
    ov = res["overhead_ms_per_sample"]
    ov["SerialRunner"] = 1e3 * _best(lambda: serial(square, range(m)), 2) / m
    ov["ProcessRunner"] = 1e3 * _best(lambda: pr(square, range(m)), 2) / m
    ov["DaskRunner"] = 1e3 * _best(lambda: dr(square, range(m)), 2) / m
    with ProcessPoolExecutor(max_workers=2) as ppe:
        list(ppe.map(square, range(4)))
        ov["ProcessPoolExecutor"] = 1e3 * _best(lambda: list(ppe.map(square, range(m))), 2) / m
    # the whole DOE layer (sampling, ids, Parquet parts, manifest, catalog) on a trivial function
    import tempfile

    from surromiss.evaluate.toys import branin

    with tempfile.TemporaryDirectory() as tmp:
        wall, rep = _timed(lambda: run_doe(branin, {"x1": (-5, 10), "x2": (0, 15)}, plan="sobol", n=512, seed=0,
                                           runner=pr, store=tmp, progress=False))
        ov["run_doe+ProcessRunner"] = 1e3 * wall / rep.n_total
    pr.close()
    dr.close()
    res["load_avg_end"] = os.getloadavg()
    try:
        res["sched_autogroup"] = Path("/proc/sys/kernel/sched_autogroup_enabled").read_text().strip() == "1"
    except OSError:
        res["sched_autogroup"] = None
    # the speed-up the runner's own cost allows on idle cores: 2 t / (t + overhead)
    t_sample = min(times["serial"]) / n
    res["seconds_per_sample_serial"] = t_sample
    res["overhead_bound_speedup_2_workers"] = {
        k: 2 * t_sample / (t_sample + 1e-3 * ov[k]) for k in ("ProcessRunner", "DaskRunner")}
    res["targets"] = {"ProcessRunner_speedup>=1.7": res["speedup_vs_serial"]["ProcessRunner"] >= 1.7,
                      "DaskRunner_speedup>=1.6": res["speedup_vs_serial"]["DaskRunner"] >= 1.6,
                      "overhead<20ms": all(v < 20 for v in ov.values())}

    print(f"{what['kind']}: {n} samples, {args.repeats} shuffled rounds, {os.cpu_count()} cores, "
          f"load {res['load_avg_start'][0]:.2f}")
    print(f"{'runner':22s} {'samples/s':>10s} {'x serial':>9s} {'cold start s':>13s}  (x serial: median of per-round ratios)")
    for k, v in res["throughput"].items():
        cs = res["cold_start_s"].get(k)
        print(f"{k:22s} {v:10.3f} {res['speedup_vs_serial'][k]:9.2f} "
              f"{'' if cs is None else f'{cs:13.3f}'}")
    print("ratios vs peers:", {k: round(v, 3) for k, v in res["ratio_vs_peers"].items()})
    print("overhead ms/sample:", {k: round(v, 3) for k, v in ov.items()})
    print("speed-up allowed by the overhead on 2 idle cores:",
          {k: round(v, 3) for k, v in res["overhead_bound_speedup_2_workers"].items()})
    print("targets:", res["targets"])
    if res.get("sched_autogroup") and res["load_avg_start"][0] > 1.5:
        print("note: the kernel shares CPU per session (sched_autogroup) and the machine is busy "
              f"(load {res['load_avg_start'][0]:.1f}): worker processes of one session cannot get "
              "more than that session's share, so measured speed-ups understate idle-machine ones")
    out = Path(args.out)
    if args.mda:
        out = out.with_name(out.stem + "_mda.json")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=2) + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
