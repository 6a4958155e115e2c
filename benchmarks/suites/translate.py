"""LTL -> Büchi translation over the corpus: our sizes and times against ltl2ba's sizes.

For every formula of ``benchmarks/data/ltl_corpus.tsv``: the states and transitions (one per source,
target and guard cube, as ltl2ba's never claims count them) of ``translate(formula)``, the
sizes ltl2ba reports there, and the median wall time of ``--repeat`` translations, each on a
cleared cache, after one warm-up. Then the totals, the formulas where ours has more states,
the median and maximum times, formula 186 (the thesis's scaling-study task), and whether
every formula also translates within a twentieth of the default ``max_states`` and a tenth of
the default ``timeout`` (the budget headroom of ``translate``).

``--ldba`` adds the limit-deterministic automaton of every formula (:func:`ltl_envs.logic.ldba.to_ldba`,
what ``LtlEnv(tracking="ldba")`` runs): its states, its largest number of jump candidates and the
time of one build from the Büchi automaton. It is opt-in because it is slow on a few formulas
(the subset part grows with the Büchi automaton's state sets: formula 137, 8 propositions, builds
3,302 states in ~20 s; the whole corpus ~30 s on this machine, against ~1 s for the rest of the suite).

``--vs spot`` compares, in the same run, our automata with Spot's (:mod:`ltl_envs.logic.spot_backend`:
``spot.translate(f, "BA", "sbacc", "small", "high")``, state-based Büchi automata, as sizes are
comparable only between state-based automata): per formula the states, transitions (guard cubes,
as above) and determinism of ``translate(f)`` (deterministic wherever a deterministic automaton of no
more states is found), of ``translate(f, deterministic=False)`` (only where it is smaller) and of
Spot's automaton (read through our HOA reader), and the median wall time of ``--repeat`` fresh
translations of each after one warm-up: ours from the text on cleared caches
(:func:`~ltl_envs.logic.translate.cache_clear`: parser, rewriting and translation caches), Spot's
the bare ``spot.translate`` call on a prebuilt ``spot.formula`` (Spot keeps no translation cache
across calls), and ``spot via`` the whole ``translate(f, backend="spot")`` on cleared caches
(formula conversion, HOA text both ways, and for formulas beyond 6 propositions or 48 nodes the
forked child that enforces the timeout); ours and Spot's also as CPU time of this process
(``own_cpu_ms``, ``spot_cpu_ms`` in the JSON), less inflated on a loaded machine. Then per-family and overall totals, the formulas where we
are larger or smaller, and the deterministic counts among the formulas where Spot's automaton is
deterministic. ``--json OUT`` writes every figure; without spottl the suite stops with one line.

``python -m benchmarks translate [--corpus PATH] [--repeat K] [--csv PATH] [--ldba] [--vs spot [--json OUT]]``
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

from benchmarks.data import corpus_path
from benchmarks.harness import Table, add_common_args, atomic_write, check_outputs, header
from ltl_envs.errors import MissingDependencyError, ResourceLimitError
from ltl_envs.logic.ldba import to_ldba
from ltl_envs.logic.translate import DEFAULT_MAX_STATES, DEFAULT_TIMEOUT, translate

__all__ = ["main", "read_corpus", "compare_with_spot", "family_totals", "DEFAULT_CORPUS"]

DEFAULT_CORPUS = corpus_path()


def read_corpus(path: Path) -> list[dict]:
    """Rows of the corpus TSV as dicts with ``id family formula ltl2ba_states ltl2ba_transitions``."""
    lines = [ln for ln in Path(path).read_text().splitlines() if ln.strip()]
    cols = lines[0].split("\t")
    rows = []
    for ln in lines[1:]:
        row = dict(zip(cols, ln.split("\t")))
        row["ltl2ba_states"] = int(row["ltl2ba_states"])
        row["ltl2ba_transitions"] = int(row["ltl2ba_transitions"])
        rows.append(row)
    return rows


def _medians(fn, repeat: int, before=None) -> tuple[float, float]:
    """Median wall and CPU seconds (this process's) of ``repeat`` calls of ``fn()`` after one
    warm-up, ``before()`` (untimed) ahead of each."""
    wall, cpu = [], []
    for k in range(repeat + 1):  # run 0 is the warm-up
        if before is not None:
            before()
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        if k:
            wall.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
    return statistics.median(wall), statistics.median(cpu)


def _time(text: str, repeat: int, **kwargs) -> float:
    """Median seconds of ``repeat`` fresh ``translate(text, **kwargs)`` calls after one warm-up."""
    return _medians(lambda: translate(text, **kwargs), repeat, translate.cache_clear)[0]


def compare_with_spot(rows: list[dict], repeat: int) -> list[dict]:
    """Per corpus row: our default and ``deterministic=False`` automata and Spot's, sizes,
    determinism and median milliseconds (module docstring), as dicts. Needs spottl."""
    from ltl_envs.logic.parse import parse
    from ltl_envs.logic.spot_backend import spot_translate, to_spot_formula

    out = []
    for r in rows:
        text = r["formula"]
        translate.cache_clear()
        own, nd, spot = translate(text), translate(text, deterministic=False), translate(text, backend="spot")
        sf = to_spot_formula(parse(text))
        out.append({
            "id": r["id"], "family": r["family"], "formula": text,
            "own_states": own.n_states, "own_transitions": own.n_transitions, "own_det": own.is_deterministic,
            "nd_states": nd.n_states, "nd_transitions": nd.n_transitions, "nd_det": nd.is_deterministic,
            "spot_states": spot.n_states, "spot_transitions": spot.n_transitions, "spot_det": spot.is_deterministic,
            "nd_ms": 1000 * _time(text, repeat, deterministic=False),
            "spot_via_ms": 1000 * _time(text, repeat, backend="spot")})
        own = _medians(lambda: translate(text), repeat, translate.cache_clear)
        spot = _medians(lambda: spot_translate(sf), repeat)
        out[-1].update({"own_ms": 1000 * own[0], "own_cpu_ms": 1000 * own[1],
                        "spot_ms": 1000 * spot[0], "spot_cpu_ms": 1000 * spot[1]})
    return out


def family_totals(results: list[dict]) -> dict[str, dict]:
    """Family -> totals of :func:`compare_with_spot` rows (and ``"all"``): formulas, states and
    transitions of each automaton, formulas where ours is larger/smaller than Spot's, Spot-
    deterministic formulas and how many of them ours is deterministic on, median milliseconds."""
    groups: dict[str, list[dict]] = {}
    for x in results:
        groups.setdefault(x["family"], []).append(x)
    groups["all"] = list(results)
    out = {}
    for fam, xs in groups.items():
        spot_det = [x for x in xs if x["spot_det"]]
        t = {"formulas": len(xs)}
        for who in ("own", "nd", "spot"):
            t[f"{who}_states"] = sum(x[f"{who}_states"] for x in xs)
            t[f"{who}_transitions"] = sum(x[f"{who}_transitions"] for x in xs)
            t[f"{who}_det"] = sum(x[f"{who}_det"] for x in xs)
            t[f"{who}_ms_median"] = statistics.median(x[f"{who}_ms"] for x in xs)
        t["spot_via_ms_median"] = statistics.median(x["spot_via_ms"] for x in xs)
        for who in ("own", "spot"):
            t[f"{who}_cpu_ms_median"] = statistics.median(x[f"{who}_cpu_ms"] for x in xs)
        t["spot_det_formulas"] = len(spot_det)
        t["own_det_where_spot_det"] = sum(x["own_det"] for x in spot_det)
        t["nd_det_where_spot_det"] = sum(x["nd_det"] for x in spot_det)
        t["own_larger_than_nd"] = sum(x["own_states"] > x["nd_states"] for x in xs)
        for who in ("own", "nd"):
            t[f"{who}_larger"] = sum(x[f"{who}_states"] > x["spot_states"] for x in xs)
            t[f"{who}_smaller"] = sum(x[f"{who}_states"] < x["spot_states"] for x in xs)
            t[f"{who}_ratio"] = t[f"{who}_states"] / max(1, t["spot_states"])
        out[fam] = t
    return out


def _vs_spot(args, rows: list[dict]) -> int:
    """``--vs spot``: the comparison table, the family totals and the targets of issue 23."""
    try:
        from ltl_envs.logic.spot_backend import spot_module

        spot = spot_module()
    except MissingDependencyError as exc:
        print(f"benchmarks translate --vs spot: {exc}")
        return 1
    print(header("translate", seed=args.seed) + f"   vs Spot {spot.version()}   repeat {args.repeat}")
    cols = ["id", "family", "ours st", "ours tr", "det", "det=F st", "det=F det", "spot st", "spot tr",
            "spot det", "ours ms", "det=F ms", "spot ms", "spot via ms"]
    table = Table(cols, widths=[5, 13, 8, 8, 4, 9, 10, 8, 8, 9, 8, 9, 8, 12])
    table.print_header()
    results = []
    for r in rows:
        (x,) = compare_with_spot([r], args.repeat)
        results.append(x)
        yn = {True: "y", False: "n"}
        table.add([x["id"], x["family"], x["own_states"], x["own_transitions"], yn[x["own_det"]], x["nd_states"],
                   yn[x["nd_det"]], x["spot_states"], x["spot_transitions"], yn[x["spot_det"]], x["own_ms"],
                   x["nd_ms"], x["spot_ms"], x["spot_via_ms"]])
    table.write_csv(args.csv)
    totals = family_totals(results)
    print()
    fam = Table(["family", "n", "ours st", "det=F st", "spot st", "ratio", "det=F ratio", "larger", "smaller",
                 "spot det", "ours det", "det=F det", "ours ms", "spot ms"],
                widths=[13, 4, 8, 9, 8, 6, 12, 7, 8, 9, 9, 10, 8, 8])
    fam.print_header()
    for name in sorted(totals, key=lambda k: (k == "all", k)):
        t = totals[name]
        fam.add([name, t["formulas"], t["own_states"], t["nd_states"], t["spot_states"], f"{t['own_ratio']:.2f}",
                 f"{t['nd_ratio']:.2f}", t["own_larger"], t["own_smaller"], t["spot_det_formulas"],
                 t["own_det_where_spot_det"], t["nd_det_where_spot_det"], t["own_ms_median"], t["spot_ms_median"]])
    a = totals["all"]
    print("\n(ours st / det=F st: translate(f) / translate(f, deterministic=False); spot det: formulas where Spot's "
          "automaton is deterministic; ours det / det=F det: how many of those ours is deterministic on)")
    larger = [f"{x['id']} ({x['own_states']} > {x['spot_states']})" for x in results
              if x["own_states"] > x["spot_states"]]
    print(f"larger than Spot's: {', '.join(larger) if larger else 'none'}")
    n_det = max(1, a["spot_det_formulas"])
    print("issue 23 targets (default translate):")
    print(f"  total states <= 1.05x Spot's:   {a['own_states']} vs {a['spot_states']} = {a['own_ratio']:.3f}x   "
          f"{'met' if a['own_ratio'] <= 1.05 else 'NOT met'}")
    print(f"  deterministic >= 90% of Spot's: {a['own_det_where_spot_det']} of {a['spot_det_formulas']} = "
          f"{a['own_det_where_spot_det'] / n_det:.0%}   {'met' if a['own_det_where_spot_det'] >= 0.9 * n_det else 'NOT met'}"
          f"   (deterministic=False: {a['nd_det_where_spot_det']} of {a['spot_det_formulas']}; formulas where the "
          f"default is larger than deterministic=False: {a['own_larger_than_nd']})")
    print(f"  median time <= Spot's:          {a['own_ms_median']:.2f} ms vs {a['spot_ms_median']:.2f} ms   "
          f"{'met' if a['own_ms_median'] <= a['spot_ms_median'] else 'NOT met'}   "
          f"(through translate(backend='spot'): {a['spot_via_ms_median']:.2f} ms)")
    print(f"                                  CPU time: {a['own_cpu_ms_median']:.2f} ms vs {a['spot_cpu_ms_median']:.2f} ms "
          f"(this process's, so a loaded machine inflates it less)")
    if args.json is not None:
        atomic_write(args.json, json.dumps({"spot_version": spot.version(), "repeat": args.repeat,
                                            "spot_options": ["BA", "sbacc", "small", "high"],
                                            "formulas": results, "families": totals}, indent=1) + "\n")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run the suite; returns 0 (a suite asserts nothing)."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks translate", description=__doc__.splitlines()[0])
    add_common_args(parser)
    parser.add_argument("--corpus", type=Path, default=DEFAULT_CORPUS, help="corpus TSV (default %(default)s)")
    parser.add_argument("--ldba", action="store_true",
                        help="also build each formula's LDBA (states, jump candidates, build time; ~30 s)")
    parser.add_argument("--vs", choices=["spot"], default=None,
                        help="compare with Spot's automata and times in the same run (needs ltl-envs[spot])")
    parser.add_argument("--json", type=Path, default=None, metavar="OUT", help="with --vs spot: every figure as JSON")
    args = parser.parse_args(argv)
    if not args.corpus.is_file():
        print(f"corpus not found at {args.corpus}; pass --corpus PATH")
        return 2
    if args.json is not None and args.vs is None:
        parser.error("--json is for --vs spot")
    check_outputs({"--corpus": args.corpus}, {"--csv": args.csv, "--json": args.json})
    rows = read_corpus(args.corpus)
    if args.vs == "spot":
        return _vs_spot(args, rows)
    print(header("translate", seed=args.seed))
    columns, widths = ["id", "family", "states", "trans", "ltl2ba st", "ltl2ba tr", "time ms"], [5, 14, 8, 8, 11, 11, 10]
    if args.ldba:
        columns, widths = columns + ["ldba st", "jumps", "ldba ms"], widths + [9, 7, 10]
    table = Table(columns, widths=widths)
    table.print_header()
    larger, times, ldba = [], {}, {}
    tot = [0, 0, 0, 0]
    for r in rows:
        a = translate(r["formula"])
        ms = 1000 * _time(r["formula"], args.repeat)
        times[r["id"]] = ms
        figs = [a.n_states, a.n_transitions, r["ltl2ba_states"], r["ltl2ba_transitions"]]
        tot = [x + y for x, y in zip(tot, figs)]
        if a.n_states > r["ltl2ba_states"]:
            larger.append(f"{r['id']} ({a.n_states} > {r['ltl2ba_states']})")
        extra = []
        if args.ldba:
            ldba[r["id"]] = _ldba(a)
            extra = list(ldba[r["id"]])
        table.add([r["id"], r["family"], *figs, ms, *extra])
    table.write_csv(args.csv)
    print(f"\ntotal states       ours {tot[0]:>6}   ltl2ba {tot[2]:>6}   ({tot[0] / max(tot[2], 1):.2f}x)")
    print(f"total transitions  ours {tot[1]:>6}   ltl2ba {tot[3]:>6}   ({tot[1] / max(tot[3], 1):.2f}x)")
    print(f"more states than ltl2ba: {', '.join(larger) if larger else 'none'}")
    ms = sorted(times.values())
    worst = max(times, key=times.get)
    print(f"time ms            median {statistics.median(ms):.2f}   max {ms[-1]:.1f} (formula {worst})")
    for r in rows:
        if r["id"] == "186":
            a = translate(r["formula"])
            print(f"formula 186        {a.n_states} states / {a.n_transitions} transitions in "
                  f"{times['186']:.1f} ms (ltl2ba: {r['ltl2ba_states']} / {r['ltl2ba_transitions']})")
    print(f"budget headroom    {_headroom(rows)}")
    if args.ldba:
        built = {k: v for k, v in ldba.items() if v[0] is not None}
        over = sorted(set(ldba) - set(built))
        states = [v[0] for v in built.values()]
        slow = max(built, key=lambda k: built[k][2]) if built else None
        ratio = sum(states) / max(1, sum(translate(r["formula"]).n_states for r in rows if r["id"] in built))
        print(f"ldba               {len(built)} built, total {sum(states)} states ({ratio:.1f}x the Büchi states), "
              f"median {statistics.median(states) if states else 0:g}, max {max(states, default=0)}; "
              f"build s total {sum(v[2] for v in built.values()) / 1000:.1f}, max {built[slow][2] / 1000 if slow else 0:.1f} "
              f"(formula {slow}); over budget: {', '.join(over) if over else 'none'}")
    return 0


def _ldba(buchi) -> tuple:
    """(LDBA states, most jump candidates, build ms) of ``buchi``, or (None, None, ms) over the
    default budgets of :func:`~ltl_envs.logic.ldba.to_ldba`."""
    t0 = time.perf_counter()
    try:
        a = to_ldba(buchi)
    except ResourceLimitError:
        return None, None, 1000 * (time.perf_counter() - t0)
    return a.n_states, a.max_jumps, 1000 * (time.perf_counter() - t0)


def _headroom(rows: list[dict]) -> str:
    """Whether every corpus formula translates with 1/20 of the default max_states and 1/10 of
    the default timeout (on a cleared cache), else the first that does not."""
    small, short = DEFAULT_MAX_STATES // 20, DEFAULT_TIMEOUT / 10
    for r in rows:
        translate.cache_clear()
        try:
            translate(r["formula"], max_states=small, timeout=short)
        except ResourceLimitError as e:
            return f"formula {r['id']} needs more than max_states={small} / timeout={short:g} ({e.limit})"
    return f"every formula fits max_states={small}, timeout={short:g} s (defaults {DEFAULT_MAX_STATES}, {DEFAULT_TIMEOUT:g} s)"


if __name__ == "__main__":
    raise SystemExit(main())
