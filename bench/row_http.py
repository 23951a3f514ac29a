"""Benchmark: a 1,000-plant row's world model on ``oxigraph serve``, decisions over HTTP.

What it measures (the target: decision latency over HTTP ≤ 5 ms p95 at 1,000 plants):

* The world model of a row where every plant's task is finished, built as
  ``bench/worldmodel.py`` builds its N-plant stores (the ``three_truss`` prior re-based per
  plant, a pose, a task with a scan of 3 detections, a family of 2 hypotheses and a look that
  saw one prediction empty), then finished as the query machine would finish it: the empty
  look refutes its hypothesis, a look under the other finds the missing truss, a new family of
  one hypothesis revises the first, the task concludes, with a decision record per step.
* Load time: the dataset is built in an embedded store (not timed), written as N-Quads and
  sent to a fresh ``oxigraph serve`` on a free loopback port, as ``hypograph row`` starts it
  (:class:`sim.server.OxigraphServer`: the binary beside this Python, a store on disk, or in
  the server's memory with ``--server memory``),
  either in one request (``--load bulk``, default: a POST of the whole dataset to the server's
  graph store, ``/store``) or one Graph Store Protocol request per named graph (``--load gsp``:
  ``POST /store?graph=IRI`` with N-Triples), never quad by quad.
* Decision latency over HTTP: for a random plant, exactly the queries the query machine runs
  for one decision (``QueryMachine.decision_facts`` on a ``WorldModel(endpoint=…)``, its
  once-per-task prior facts already read; on an endpoint one query, ``select_decision.rq``),
  timed end to end: median and p95, and per query. The same decisions on the embedded store
  that was built (seven queries) are interleaved with them, so the HTTP overhead is the
  difference under the same background load; the facts of both are checked to be the same.
* Rows of several sizes (default 100 and 1,000 plants), each on a fresh server: a decision's
  work is keyed by its task, so its latency should not grow with the row.

Run from the repository root::

    python bench/row_http.py                     # 100 and 1,000 plants, 1,000 decisions each
    python bench/row_http.py --quick             # 50 plants, 100 decisions (CI smoke, < 30 s)
    python bench/row_http.py --plants 1000 --load gsp --server memory
    python bench/row_http.py --markdown bench/ROW_HTTP_RESULTS.md   # also write the table
"""

from __future__ import annotations

import argparse
import http.client
import os
import platform
import random
import statistics
import sys
import time
import urllib.parse
from collections.abc import Sequence
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))  # the sibling benchmark's builders

import pyoxigraph as ox
from worldmodel import (
    MODEL,
    OxigraphRun,
    Plant,
    Sample,
    percentile,
    rebase,
    sample,
    source_version,
    template_quads,
    write_episode,
)

from reasoner.records import DetectionRecord, ExecutionRecord, HypothesisRecord, ViewpointRecord
from reasoner.world_model import WorldModel
from sim.server import OxigraphServer

TARGET_P95_MS = 5.0
FULL_PLANTS = (100, 1_000)
QUICK_PLANTS = 50


# --- the row's world model, every task finished -----------------------------------------------


def finish_episode(wm: WorldModel, task: ox.NamedNode, plant: str,
                   skills: dict[str, ox.NamedNode], rng: random.Random) -> None:
    """Finish the task ``write_episode`` left open, as the query machine would.

    The look it ended with saw a prediction of the first hypothesis empty: that refutes it. A
    look under the second finds the truss it predicts; the detections are matched again into a
    family of one hypothesis (revising the first family), which concludes the task. Every step
    is a decision record.
    """
    first, second = wm.hypotheses(task)
    region = wm.looked_regions(task)[0]
    scan, look = (e.iri for e in wm.executions(task))
    states = {s.iri: s for s in wm.family_state(task)}
    step = wm.write_decision(task, rule_files=["decide.lp"], atoms=["refuted"], queries=[],
                             status="continue", informed_by=[scan, look])
    (missing,) = states[first.iri].predicted
    wm.refute(first.iri, truss=missing, region=region.iri, execution=look, decision=step)
    (target, (low, high)), = states[second.iri].predicted.items()
    x, y, z = wm.to_robot_frame(plant, (0.0, 0.0, (low + high) / 2))
    found = ExecutionRecord(
        skills["TargetedLook"], hypothesis=second.iri, target=target,
        viewpoints=[ViewpointRecord((x - 0.4, y, z), (x, y, z), True)],
        detections=[DetectionRecord((x - 0.05, y, z + rng.gauss(0, 0.01)), 0.02, 4)],
        looked=(low, high), events=["completed"],
    )
    execution, (new,) = wm.write_execution(task, found)
    associations = {**states[second.iri].associations, new: target}
    detections = [d.iri for d in wm.detections(task)]
    outliers = tuple(d for d in detections if d not in associations)
    step = wm.write_decision(task, rule_files=["decide.lp"], atoms=["associate"], queries=[],
                             status="continue", informed_by=[execution])
    _, (hypothesis,) = wm.write_family(task, [HypothesisRecord(associations, outliers=outliers)],
                                       derived_from=detections, revises=first.family,
                                       decision=step)
    step = wm.write_decision(task, rule_files=["decide.lp"], atoms=["done"], queries=[],
                             status="done")
    wm.conclude(task, hypothesis, decision=step)


def build(n: int, seed: int) -> tuple[WorldModel, list[Plant]]:
    """An embedded world model of an ``n``-plant row, every plant's task concluded."""
    rng = random.Random(seed)
    template = template_quads()
    wm = WorldModel()
    names = [f"p{i:05d}" for i in range(n)]
    wm.insert([q for name in names for q in rebase(template, name)])
    skills = {s.capability: s.iri for s in wm.skills()}
    model = wm.trusses(names[0])
    truss_names = [t.name for t in model]
    ranges = {t.name: (t.z_min, t.z_max) for t in model}
    plants = []
    for name in names:
        task = write_episode(wm, name, skills, truss_names, ranges, rng)
        finish_episode(wm, task, name, skills, rng)
        plants.append(Plant(name, task))
    return wm, plants


# --- loading the server ------------------------------------------------------------------------


def load(url: str, wm: WorldModel, how: str) -> tuple[float, int]:
    """Send the embedded world model's dataset to the server on one kept-alive connection; the
    seconds it took (from the serialisation on) and the number of requests."""
    connection = http.client.HTTPConnection(urllib.parse.urlsplit(url).netloc, timeout=600)

    def post(target: str, body: bytes, content_type: str) -> None:
        connection.request("POST", target, body=body, headers={"Content-Type": content_type})
        response = connection.getresponse()
        answer = response.read()
        if response.status >= 300:
            raise SystemExit(f"the server refused {target}: {answer[:200]!r}")

    start = time.perf_counter()
    try:
        if how == "bulk":
            post("/store", wm.dump(ox.RdfFormat.N_QUADS), "application/n-quads")
            return time.perf_counter() - start, 1
        graphs: dict[str, list[ox.Triple]] = {}
        for q in ox.parse(wm.dump(ox.RdfFormat.N_QUADS), format=ox.RdfFormat.N_QUADS):
            key = "" if isinstance(q.graph_name, ox.DefaultGraph) else q.graph_name.value
            graphs.setdefault(key, []).append(q.triple)
        for graph, triples in graphs.items():
            target = urllib.parse.urlencode({"graph": graph}) if graph else "default"
            post(f"/store?{target}", ox.serialize(triples, format=ox.RdfFormat.N_TRIPLES) or b"",
                 "application/n-triples")
        return time.perf_counter() - start, len(graphs)
    finally:
        connection.close()


# --- measuring --------------------------------------------------------------------------------


def same_facts(remote: WorldModel, local: WorldModel, plants: Sequence[Plant]) -> None:
    """The decision's facts over HTTP are those of the embedded store (else stop)."""
    from reasoner.query_machine import QueryMachine

    for plant in plants:
        facts = [sorted(map(str, QueryMachine(wm, plant.name, {}).decision_facts(plant.task)))
                 for wm in (remote, local)]
        if facts[0] != facts[1]:
            raise SystemExit(f"the decision facts of {plant.name} differ over HTTP")


def latency(sample_: Sample) -> dict[str, Any]:
    """Median and p95 of whole decisions (ms), and the per-query medians."""
    ms = [d * 1e3 for d in sample_.decisions]
    summary = sample_.summary()
    return {"repeats": len(ms), "median_ms": statistics.median(ms),
            "p95_ms": percentile(ms, 0.95), "per_query_ms": summary["per_query_ms"],
            "calls": summary["calls"]}


def round_trip_ms(wm: WorldModel, repeat: int) -> float:
    """The median time of ``ASK {}`` over HTTP (ms): a request's cost with nothing to evaluate."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        wm.ask("ASK {}")
        times.append(time.perf_counter() - start)
    return statistics.median(times) * 1e3


def run(plants_n: int, how: str, repeat: int, seed: int, server: str = "disk") -> dict[str, Any]:
    """Build the row, load it into a fresh server, and time decisions over HTTP and embedded."""
    start = time.perf_counter()
    local, plants = build(plants_n, seed)
    result: dict[str, Any] = {"plants": plants_n, "quads": local.quad_count(),
                              "graphs": len(local.graphs()),
                              "build_s": time.perf_counter() - start, "load": how,
                              "server": server}
    with OxigraphServer(memory=server == "memory") as running:
        url = running.url
        result["load_s"], result["requests"] = load(url, local, how)
        remote = WorldModel(endpoint=url)
        if remote.quad_count() != result["quads"]:
            raise SystemExit(f"the server holds {remote.quad_count()} quads, not {result['quads']}")
        rng = random.Random(seed + 1)
        same_facts(remote, local, rng.sample(plants, min(3, len(plants))))
        runs = [OxigraphRun(remote, "facts"), OxigraphRun(local, "facts")]
        sample(runs, [plants, plants], rng, 20, 20, 0.0)  # warm up
        http, embedded = sample(runs, [plants, plants], rng, repeat, repeat, 0.0)
        result["http"], result["embedded"] = latency(http), latency(embedded)
        result["floor_ms"] = round_trip_ms(remote, repeat)
        remote.close()
    result["loadavg"] = os.getloadavg()[0]
    local.close()
    return result


# --- reporting and the command line -----------------------------------------------------------


def report(results: Sequence[dict[str, Any]]) -> str:
    """The tables of one run (a row per size) and its PASS/FAIL line (at the largest row)."""
    first, last = results[0], results[-1]
    on = "in memory" if first["server"] == "memory" else "on disk"
    lines = [
        f"Decision latency over HTTP on `oxigraph serve` ({MODEL}, every task concluded; commit "
        f"{source_version()}; pyoxigraph {ox.__version__}, Python {platform.python_version()}, "
        f"{platform.machine()}, {os.cpu_count()} CPUs; the server's store {on}; load avg: the "
        "machine's at the end of each size)",
        "",
        "| plants | quads | graphs | load | requests | load (s) | HTTP median (ms) | HTTP p95 (ms) "
        "| embedded median (ms) | embedded p95 (ms) | ASK {} (ms) | decisions | load avg |",
        "|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in results:
        h, e = r["http"], r["embedded"]
        lines.append(
            f"| {r['plants']:,} | {r['quads']:,} | {r['graphs']:,} | {r['load']} "
            f"| {r['requests']:,} | {r['load_s']:.2f} | {h['median_ms']:.3f} | {h['p95_ms']:.3f} "
            f"| {e['median_ms']:.3f} | {e['p95_ms']:.3f} | {r['floor_ms']:.3f} | {h['repeats']} "
            f"| {r['loadavg']:.1f} |")
    for store in ("http", "embedded"):
        lines += ["", f"Per query {'over HTTP' if store == 'http' else 'on the embedded store'} "
                  "(median ms per call; calls per decision):", "",
                  "| query | calls | " + " | ".join(f"{r['plants']:,} plants" for r in results)
                  + " |", "|---|---:|" + "---:|" * len(results)]
        for name, calls in last[store]["calls"].items():
            cells = " | ".join(f"{r[store]['per_query_ms'].get(name, float('nan')):.3f}"
                               for r in results)
            lines.append(f"| {name} | {calls} | {cells} |")
    lines += ["", "`ASK {}` is a request that evaluates nothing: the fixed cost of one request; "
              "the rest of the difference to the embedded store is the server's work on its "
              f"{'in-memory' if first['server'] == 'memory' else 'on-disk'} store (parsing and "
              "planning the query, evaluating it, writing the results as JSON) and the client's "
              "reading of them."]
    passed = last["http"]["p95_ms"] <= TARGET_P95_MS
    lines += ["", f"{'PASS' if passed else 'FAIL'}: decision over HTTP ≤ {TARGET_P95_MS} ms p95 at "
              f"{last['plants']:,} plants: {last['http']['p95_ms']:.3f} ms"]
    return "\n".join(lines)


def sizes(text: str) -> list[int]:
    """``--plants``: one size or several, comma-separated, each a positive integer."""
    try:
        found = [int(part) for part in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a size or sizes like 100,1000"
                                         ) from None
    if not found or min(found) < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: every size must be positive")
    return found


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        description="Time the query machine's decisions over HTTP on oxigraph serve, with a "
        "row of plants whose tasks are all finished.")
    parser.add_argument("--quick", action="store_true",
                        help=f"{QUICK_PLANTS} plants, 100 decisions (a smoke run)")
    parser.add_argument("--plants", type=sizes, help="plants in the row, or several sizes "
                        f"comma-separated, each on a fresh server (default {FULL_PLANTS[0]},"
                        f"{FULL_PLANTS[1]})")
    parser.add_argument("--load", choices=("bulk", "gsp"), default="bulk",
                        help="bulk: the whole dataset in one POST to /store (default); gsp: one "
                        "Graph Store Protocol POST per named graph")
    parser.add_argument("--server", choices=("disk", "memory"), default="disk",
                        help="the server's store: on disk, as hypograph row starts it (default), "
                        "or in its memory")
    parser.add_argument("--repeat", type=int, help="decisions timed (default 1000, quick 100)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--markdown", type=Path, help="also write the report to this file")
    parser.add_argument("--check", action="store_true", help="exit 1 if the target fails")
    args = parser.parse_args(argv)
    args.plants = args.plants or ([QUICK_PLANTS] if args.quick else list(FULL_PLANTS))
    args.repeat = args.repeat or (100 if args.quick else 1000)
    if args.repeat < 1:
        parser.error("--repeat must be positive")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    started = time.perf_counter()
    results = [run(n, args.load, args.repeat, args.seed, args.server) for n in args.plants]
    text = report(results) + f"\n\n({sum(r['build_s'] for r in results):.0f} s to build the " \
        f"rows, {time.perf_counter() - started:.0f} s in all)"
    print(text)
    if args.markdown:
        args.markdown.write_text(text + "\n")
    return 1 if args.check and results[-1]["http"]["p95_ms"] > TARGET_P95_MS else 0


if __name__ == "__main__":
    sys.exit(main())
