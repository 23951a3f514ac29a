"""The ``hypograph`` command line.

    hypograph validate FILE.ttl…            syntax + SHACL + OWL consistency, every violation listed
    hypograph query FILE.rq [--store P | --endpoint URL] [--plant NAME] [--format table|json|csv]
    hypograph load FILE… --store PATH       plant models (.ttl), or datasets (.trig, .nq)
    hypograph dump --store PATH [--format trig|nquads]
    hypograph run [--scenario FILE] [--episode I] [--seed S] [--json] …   one episode
    hypograph report [--store P | --endpoint URL] [--task IRI] [--json]   a stored task's report
    hypograph sim --scenario FILE --skill A [--json] [--save-images DIR]   one skill alone
    hypograph experiment [--situations …] [--episodes N] [--jobs J] [--out DIR]

User errors print one line on stderr and exit with status 1 (2 for bad arguments).
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import sys
from collections.abc import Sequence
from pathlib import Path

import pyoxigraph as ox

from reasoner.errors import HypographError, InputError, QueryError, SkillError
from reasoner.resources import plant_model_path
from reasoner.store import Row
from reasoner.validation import validate_file
from reasoner.vocabulary import PLANT_BASE, PREFIXES, RUN_BASE, plant_base, plant_iri, prior_graph
from reasoner.world_model import WorldModel, open_world_model


def _store_options(parser: argparse.ArgumentParser) -> None:
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--store", metavar="PATH", help="on-disk store folder (created if missing)")
    where.add_argument("--endpoint", metavar="URL", help="SPARQL 1.1 endpoint, e.g. http://127.0.0.1:7878")


def short_iri(value: str) -> str:
    """Abbreviate an IRI with the well-known prefixes (``hg:``, ``plant:``, ``run:``…)."""
    for prefix, base in (*PREFIXES.items(), ("plant", PLANT_BASE), ("run", RUN_BASE)):
        if value.startswith(base) and len(value) > len(base):
            return f"{prefix}:{value[len(base):]}"
    return f"<{value}>"


def _cell(term: object, full: bool) -> str:
    if isinstance(term, ox.NamedNode):
        return term.value if full else short_iri(term.value)
    if isinstance(term, ox.Literal):
        return term.value
    return "" if term is None else str(term)


def format_rows(names: Sequence[str], rows: Sequence[Row], fmt: str, full: bool = False) -> str:
    """Render query results as an aligned table, JSON (list of objects) or CSV."""
    cells = [[_cell(row.get(n), full) for n in names] for row in rows]
    if fmt == "json":
        return json.dumps([dict(zip(names, c, strict=True)) for c in cells], indent=2)
    if fmt == "csv":
        out = io.StringIO()
        writer = csv.writer(out, lineterminator="\n")
        writer.writerow(names)
        writer.writerows(cells)
        return out.getvalue().rstrip("\n")
    widths = [max([len(n), *(len(c[i]) for c in cells)]) for i, n in enumerate(names)]
    line = "  ".join(n.ljust(w) for n, w in zip(names, widths, strict=True))
    rule = "  ".join("-" * w for w in widths)
    body = ["  ".join(v.ljust(w) for v, w in zip(c, widths, strict=True)) for c in cells]
    return "\n".join([line, rule, *body, f"({len(rows)} row{'s' if len(rows) != 1 else ''})"])


def _parse_binding(text: str) -> tuple[str, ox.NamedNode | ox.Literal]:
    if "=" not in text:
        raise InputError(f"--bind {text!r}: expected VAR=VALUE (VALUE an <IRI> or a literal)")
    name, value = text.split("=", 1)
    name = name.lstrip("?")
    if value.startswith("<") and value.endswith(">"):
        return name, ox.NamedNode(value[1:-1])
    if value.startswith(("http://", "https://")):
        return name, ox.NamedNode(value)
    return name, ox.Literal(value)


# --- commands --------------------------------------------------------------------------------


def cmd_validate(args: argparse.Namespace) -> int:
    invalid = 0
    for path in args.files:
        base = args.base or plant_base(Path(path).stem)
        report = validate_file(Path(path), base_iri=base, owl=not args.no_owl)
        if report.valid:
            print(f"{path}: valid ({', '.join(report.checks)})")
        else:
            invalid += 1
            print(f"{path}: {len(report.violations)} violation(s)")
            for line in report.violations:
                print(f"  {line}")
    return 1 if invalid else 0


def _open(args: argparse.Namespace) -> WorldModel:
    return open_world_model(store=args.store, endpoint=args.endpoint)


def cmd_query(args: argparse.Namespace) -> int:
    path = Path(args.file)
    if not path.is_file():
        raise InputError(f"{path}: no such query file")
    text = path.read_text()
    with _open(args) as wm:
        if not args.store and not args.endpoint:
            for model in args.model or ["three_truss"]:
                wm.load_plant(model)
        substitutions: dict[str, ox.NamedNode | ox.Literal] = {}
        if args.plant:
            wm.require_plant(args.plant)
            inputs = {"plant": plant_iri(args.plant), "prior": prior_graph(args.plant)}
            substitutions.update({k: v for k, v in inputs.items() if f"?{k}" in text})
        for binding in args.bind or []:
            name, term = _parse_binding(binding)
            substitutions[name] = term
        graphs = wm.graphs()
        default = [ox.NamedNode(g) for g in args.graph] if args.graph else graphs
        try:
            names, rows = wm.run_query(
                text, substitutions, default_graph=default, named_graphs=graphs
            )
        except QueryError as error:
            raise QueryError(f"{path}: {error}") from None
        print(format_rows(names, rows, args.format, args.full_iris))
    return 0


def cmd_load(args: argparse.Namespace) -> int:
    if not args.store and not args.endpoint:
        raise InputError("load needs --store PATH or --endpoint URL (an in-memory load would be lost)")
    with _open(args) as wm:
        quads: list[ox.Quad] = []
        loaded = []
        for file in args.files:
            path = Path(file)
            if path.suffix == ".ttl":
                name, plant_quads = wm.plant_quads(plant_model_path(path),
                                                   args.plant if len(args.files) == 1 else None)
                quads += plant_quads
                loaded.append(f"plant {name!r} from {path}"
                              + ("" if plant_quads else " (already loaded, kept)"))
            else:
                dataset = wm.dataset_quads(path)
                quads += dataset
                loaded.append(f"{len(dataset)} quads from {path}")
        wm.insert(quads)
        for line in loaded:
            print(f"loaded {line}")
    return 0


def cmd_dump(args: argparse.Namespace) -> int:
    fmt = {"trig": ox.RdfFormat.TRIG, "nquads": ox.RdfFormat.N_QUADS}[args.format]
    with _open(args) as wm:
        data = wm.dump(fmt)
    if args.output:
        Path(args.output).write_bytes(data)
    else:
        sys.stdout.write(data.decode())
    return 0


# The simulator's jobs: the only place the reasoner loads sim (and so pybullet), on demand.


def cmd_run(args: argparse.Namespace) -> int:
    from sim import run

    return run.cmd_run(args)


def cmd_sim(args: argparse.Namespace) -> int:
    from sim import run

    return run.cmd_sim(args)


def cmd_report(args: argparse.Namespace) -> int:
    if args.store is not None and not Path(args.store).exists():
        raise InputError(f"no store at {args.store} (report only reads: run an episode with "
                         "--store first)")
    from sim import report

    return report.cmd_report(args)


def cmd_experiment(args: argparse.Namespace) -> int:
    from sim import experiment

    return experiment.cmd_experiment(args)


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} is not at least 1")
    return value


def _positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds") from None
    if not 0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"{text} is not a positive, finite number of seconds")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hypograph",
        description="Knowledge-driven active perception with multiple hypotheses in an RDF world model.",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("validate", help="check Turtle files: syntax, SHACL shapes, OWL consistency")
    p.add_argument("files", nargs="+", metavar="FILE.ttl")
    p.add_argument("--no-owl", action="store_true", help="skip the OWL check (HermiT needs Java)")
    p.add_argument("--base", metavar="IRI", help="base IRI for relative IRIs (default: the plant's)")
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("query", help="run a SPARQL query file against a world model")
    p.add_argument("file", metavar="FILE.rq")
    _store_options(p)
    p.add_argument("--plant", help="bind ?plant (and ?prior) to this plant")
    p.add_argument("--model", action="append", metavar="MODEL",
                   help="plant model to load into the in-memory store (default three_truss)")
    p.add_argument("--bind", action="append", metavar="VAR=VALUE", help="bind another input")
    p.add_argument("--graph", action="append", metavar="IRI",
                   help="default graph (repeatable; default: the union of all named graphs)")
    p.add_argument("--format", choices=["table", "json", "csv"], default="table")
    p.add_argument("--full-iris", action="store_true", help="print IRIs unabbreviated")
    p.set_defaults(func=cmd_query)

    p = sub.add_parser("load", help="validate and load plant models or datasets into a store")
    p.add_argument("files", nargs="+", metavar="FILE")
    _store_options(p)
    p.add_argument("--plant", help="plant name for a single model file (default: file stem)")
    p.set_defaults(func=cmd_load)

    p = sub.add_parser("dump", help="print the whole store with its named graphs")
    _store_options(p)
    p.add_argument("--format", choices=["trig", "nquads"], default="trig")
    p.add_argument("-o", "--output", metavar="FILE")
    p.set_defaults(func=cmd_dump)

    p = sub.add_parser("run", help="run one episode of the active-perception task")
    p.add_argument("--scenario", metavar="FILE", help="scenario TOML (default: situation 2.1)")
    p.add_argument("--episode", type=int, default=0)
    p.add_argument("--seed", type=int, help="override the scenario's seed")
    p.add_argument("--json", action="store_true", help="print the report as one JSON object")
    _store_options(p)
    p.add_argument("--gui", action="store_true", help="show the pybullet GUI")
    p.add_argument("--save-images", metavar="DIR", help="save every camera image as PNG")
    p.add_argument("--width", type=int, default=320, help="image width (height = 3/4)")
    p.add_argument("--plant", help="plant name in the world model (default: the scenario's prior)")
    p.add_argument("--max-hypotheses", type=_positive_int, metavar="N",
                   help="at most N hypotheses per family; a family with more is incomplete and "
                        "the task ends undetermined (default: the world model's "
                        "hg:ReasoningBounds, else 32)")
    p.add_argument("--solve-timeout", type=_positive_seconds, metavar="S",
                   help="bound in seconds on each clingo solve; a result cut short is never "
                        "concluded from (default: the world model's hg:ReasoningBounds, else 5)")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("report", help="print the report of a stored task, rebuilt from the world model")
    _store_options(p)
    p.add_argument("--task", metavar="IRI", help="the task (default: the newest in the store)")
    p.add_argument("--json", action="store_true", help="print the JSON report, as run --json")
    p.set_defaults(func=cmd_report)

    p = sub.add_parser("sim", help="run one skill alone on one episode of a scenario")
    p.add_argument("--scenario", metavar="FILE", required=True)
    p.add_argument("--skill", choices=["A", "B"], default="A")
    p.add_argument("--episode", type=int, default=0)
    p.add_argument("--seed", type=int)
    p.add_argument("--json", action="store_true")
    p.add_argument("--gui", action="store_true")
    p.add_argument("--save-images", metavar="DIR")
    p.add_argument("--width", type=int, default=320)
    p.add_argument("--truss", help="Skill B: the model truss to look for (default: the lowest)")
    p.set_defaults(func=cmd_sim)

    p = sub.add_parser("experiment", help="reproduce the paper's Table I and Fig. 9")
    p.add_argument("--situations", help="comma-separated situation names (default: all)")
    p.add_argument("--episodes", type=int, help="episodes per situation (default: the paper's)")
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--out", default="results", metavar="DIR")
    p.add_argument("--quick", action="store_true", help="3 episodes per situation, small images")
    p.add_argument("--width", type=int, default=320)
    p.add_argument("--design-time-perception", action="store_true",
                   help="perception as configured at design time (the paper's): do not split "
                        "clusters by the model's tomatoes per truss")
    p.set_defaults(func=cmd_experiment)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``hypograph`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code: int = args.func(args)
        return code
    except (HypographError, SkillError) as error:
        print(f"hypograph: error: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("hypograph: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
