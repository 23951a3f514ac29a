"""The ``hypograph`` command line.

    hypograph validate FILE.ttl…            syntax + SHACL + OWL consistency, every violation listed
    hypograph query FILE.rq [--store P | --endpoint URL] [--plant NAME] [--format table|json|csv|tsv|xml]
    hypograph load FILE… --store PATH       plant models (.ttl), or datasets (.trig, .nq)
    hypograph dump --store PATH [--format trig|nquads|jsonld]
    hypograph run [--scenario FILE] [--episode I] [--seed S] [--json] …   one episode
    hypograph report [--store P | --endpoint URL] [--task IRI] [--json] [--html FILE]   its report
    hypograph graph [--store P | --endpoint URL] [--task IRI] [--out FILE.svg|.png|.html|.dot]
    hypograph sim --scenario FILE --skill A [--json] [--save-images DIR]   one skill alone
    hypograph experiment [--situations …] [--episodes N] [--jobs J | --scheduler ADDR] [--out DIR]
    hypograph revisit --scenario FILE [--store P] [--json]                one plant, visit by visit
    hypograph row --scenario FILE --robots R [--endpoint URL] [--scheduler ADDR] [--json]
    hypograph rules FILE.lp… [clingo options]                             the stock clingo

User errors print one line on stderr (``hypograph: error: …``) and exit with status 1, or 2 for
bad arguments; nothing prints a traceback (an unexpected exception is one line too, naming itself
as a bug, with status 70; ``HYPOGRAPH_TRACEBACK=1`` shows where it came from). A command that
only reads (``query``, ``dump``, ``report``, ``graph``) refuses a store folder that does not exist instead
of creating an empty one, and ``query`` refuses ``SERVICE`` (federation) unless allowed.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import os
import re
import sys
import urllib.parse
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

import pyoxigraph as ox

from reasoner.errors import HypographError, InputError, QueryError, SkillError
from reasoner.planning import DEFAULT_PLANNER, PLANNERS
from reasoner.resources import example_queries, example_query, plant_model_path
from reasoner.rule_engine import clingo_application
from reasoner.store import Row
from reasoner.validation import validate_file
from reasoner.vocabulary import PLANT_BASE, PREFIXES, RUN_BASE, plant_base, plant_iri
from reasoner.world_model import WorldModel, open_world_model
from reasoner.world_model.prior import PlantLoad

IMAGE_WIDTHS = (16, 1280)
"""The image widths ``--width`` accepts (pixels, inclusive): ``sim.camera.IMAGE_WIDTHS``, which
the command line does not import (it loads the simulator only for its jobs)."""


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows an option's default after its help when it has one worth showing.

    A flag (default False) and an option whose default is None (its help says in words what
    happens without it) get no ``(default: …)``; every other default is printed from the parser
    itself, so the help cannot drift from the code.
    """

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if action.default is None or action.default is False or "%(default)" in (action.help or ""):
            return action.help
        return super()._get_help_string(action)


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line, like every other error of hypograph."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", _HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"hypograph: error: {message} (see {self.prog} --help)\n")


def _store_options(parser: argparse.ArgumentParser, *, creates: bool = True) -> None:
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--store", metavar="PATH",
                       help="on-disk store folder (created if missing)" if creates else
                       "on-disk store folder (must exist: this command only reads)")
    where.add_argument("--endpoint", metavar="URL", type=_endpoint,
                       help="SPARQL 1.1 endpoint, e.g. http://127.0.0.1:7878")


# --- argument types: each check fails as "argument --X: <what is wrong>" -------------------


def _natural(what: str, *, least: int = 0) -> Callable[[str], int]:
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if value < least:
            raise argparse.ArgumentTypeError(
                f"{value} is negative: {what}" if least == 0 else f"{value} is not at least {least}")
        return value

    return parse


def _positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds") from None
    if not 0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"{text} is not a positive, finite number of seconds")
    return value


def _width(text: str) -> int:
    low, high = IMAGE_WIDTHS
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number of pixels") from None
    if not low <= value <= high:
        raise argparse.ArgumentTypeError(f"{value}: an image is {low} to {high} pixels wide")
    return value


def _endpoint(text: str) -> str:
    parts = urllib.parse.urlsplit(text)
    if parts.scheme not in ("http", "https") or not parts.netloc or " " in text:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not an http(s) URL (e.g. http://127.0.0.1:7878)")
    return text


_IRI_UNSAFE = set("/#<> \"{}|\\^`")


def _plant_name(text: str) -> str:
    if not text or _IRI_UNSAFE & set(text) or not text.isprintable():
        raise argparse.ArgumentTypeError(
            f"plant name {text!r} is not usable in an IRI (no spaces or any of / # < > \" {{ }} "
            "| \\ ^ `)")
    return text


def _iri(text: str) -> str:
    try:
        iri = ox.NamedNode(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(f"{text!r} is not an IRI: {error}") from None
    if not urllib.parse.urlsplit(iri.value).scheme:
        raise argparse.ArgumentTypeError(f"{text!r} is not an absolute IRI")
    return text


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


RESULTS_FORMATS = {"json": ox.QueryResultsFormat.JSON, "csv": ox.QueryResultsFormat.CSV,
                   "tsv": ox.QueryResultsFormat.TSV, "xml": ox.QueryResultsFormat.XML}
"""``query --format``: the SPARQL 1.1 results formats, written by pyoxigraph (``table`` is ours)."""
DUMP_FORMATS = {"trig": ox.RdfFormat.TRIG, "nquads": ox.RdfFormat.N_QUADS,
                "jsonld": ox.RdfFormat.JSON_LD}


def format_rows(names: Sequence[str], rows: Sequence[Row], full: bool = False) -> str:
    """Render query results as an aligned table, for people (IRIs abbreviated unless ``full``)."""
    cells = [[_cell(row.get(n), full) for n in names] for row in rows]
    widths = [max([len(n), *(len(c[i]) for c in cells)]) for i, n in enumerate(names)]
    line = "  ".join(n.ljust(w) for n, w in zip(names, widths, strict=True))
    rule = "  ".join("-" * w for w in widths)
    body = ["  ".join(v.ljust(w) for v, w in zip(c, widths, strict=True)) for c in cells]
    return "\n".join([line, rule, *body, f"({len(rows)} row{'s' if len(rows) != 1 else ''})"])


def _binding(text: str) -> tuple[str, ox.NamedNode | ox.Literal]:
    """``VAR=VALUE``: VALUE an ``<IRI>``, a bare ``http(s)://`` IRI, or else a literal."""
    if "=" not in text:
        raise argparse.ArgumentTypeError(
            f"{text!r}: expected VAR=VALUE (VALUE an <IRI> or a literal)")
    name, value = text.split("=", 1)
    name = name.removeprefix("?").removeprefix("$")
    try:
        ox.Variable(name)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r}: {name!r} is not a SPARQL variable name (expected VAR=VALUE)"
            if name else f"{text!r}: no variable name before '=' (expected VAR=VALUE)") from None
    iri = value[1:-1] if value.startswith("<") and value.endswith(">") else \
        value if value.startswith(("http://", "https://")) else None
    if iri is None:
        return name, ox.Literal(value)
    if not iri:
        raise argparse.ArgumentTypeError(f"{text!r}: <> is an empty IRI")
    try:
        node = ox.NamedNode(iri)
    except ValueError as error:
        raise argparse.ArgumentTypeError(
            f"{text!r}: <{iri}> is not an IRI ({error})") from None
    if not urllib.parse.urlsplit(iri).scheme:
        raise argparse.ArgumentTypeError(f"{text!r}: <{iri}> is not an absolute IRI")
    return name, node


# The tokens of SPARQL that can hide the keyword SERVICE: IRIs, strings and comments (in this
# order of precedence); words and variables; numbers, so that "1e" is not a word.
_TOKENS = re.compile(r"""
    (?P<iri> <[^<>"{}|^`\\\x00-\x20]*> )
  | (?P<string> \"\"\"(?:[^"\\]|\\.|"(?!""))*\"\"\" | '''(?:[^'\\]|\\.|'(?!''))*'''
              | "(?:[^"\\\n]|\\.)*" | '(?:[^'\\\n]|\\.)*' )
  | (?P<comment> \#[^\n]* )
  | (?P<variable> [?$]\w+ )
  | (?P<number> \d[\w.]* )
  | (?P<word> [^\W\d][\w.\-]*(?::[^\s{}()<>;,"']*)? | :[^\s{}()<>;,"']* )
""", re.VERBOSE | re.DOTALL)


def service_calls(query: str) -> list[tuple[int, str]]:
    """The ``SERVICE`` clauses of ``query``: the line of each and what it calls.

    The query text is split into SPARQL tokens, so ``SERVICE`` in a comment, a string, an IRI
    or a name (``ex:service``, ``?service``) is not a call.

    Example:
        >>> service_calls('# SERVICE <x>\\nSELECT * { SERVICE SILENT <http://e/sparql> { ?s ?p ?o } }')
        [(2, '<http://e/sparql>')]
    """
    tokens = [(m.lastgroup, m.group(), m.start()) for m in _TOKENS.finditer(query)]
    code = [(kind, value, at) for kind, value, at in tokens if kind not in ("comment", "string")]
    calls = []
    for i, (kind, value, at) in enumerate(code):
        if kind == "word" and value.upper() == "SERVICE":
            rest = [v for _, v, _ in code[i + 1:i + 3]]
            target = rest[1] if rest and rest[0].upper() == "SILENT" and len(rest) > 1 else \
                rest[0] if rest else "?"
            calls.append((query.count("\n", 0, at) + 1, target))
    return calls


def _read_store(args: argparse.Namespace) -> None:
    """Refuse ``--store PATH`` of a command that only reads if there is no store at PATH."""
    if args.store is None:
        return
    path = Path(args.store)
    if not path.exists():
        raise InputError(f"no store at {path} ({args.command} only reads: give the folder of an "
                         "existing store, e.g. one written by hypograph load or run --store)")
    if not path.is_dir():
        raise InputError(f"{path} is a file, not a store folder")


# --- commands --------------------------------------------------------------------------------


def cmd_validate(args: argparse.Namespace) -> int:
    invalid = 0
    for path in args.files:
        base = args.base or plant_base(args.plant or Path(path).stem)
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
    timeout = getattr(args, "query_timeout", None)
    if timeout is None:
        return open_world_model(store=args.store, endpoint=args.endpoint)
    return open_world_model(store=args.store, endpoint=args.endpoint, query_timeout=timeout)


def _query_path(args: argparse.Namespace) -> Path:
    """The query file of ``hypograph query``: FILE.rq, or ``--example NAME``."""
    if (args.file is None) == (args.example is None):
        raise InputError("query needs a query file FILE.rq or --example NAME (not both); the "
                         f"examples: {', '.join(example_queries()) or 'none'}")
    return Path(args.file) if args.file is not None else example_query(args.example)


def cmd_query(args: argparse.Namespace) -> int:
    path = _query_path(args)
    if not path.is_file():
        raise InputError(f"{path}: no such query file")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a text file (a query is UTF-8 SPARQL)") from None
    except OSError as error:
        raise InputError(f"{path}: cannot read: {error.strerror or error}") from None
    calls = service_calls(text)
    if calls and not args.allow_service:
        line, target = calls[0]
        raise QueryError(f"{path}: line {line}: SERVICE {target} would send the query to another "
                         "endpoint over HTTP; pass --allow-service to allow federation")
    _read_store(args)
    with _open(args) as wm:
        if not args.store and not args.endpoint:
            for model in args.model or ["three_truss"]:
                wm.load_plant(model)
        substitutions: dict[str, ox.NamedNode | ox.Literal] = {}
        if args.plant:
            wm.require_plant(args.plant)
            inputs = {"plant": plant_iri(args.plant), "prior": wm.prior_graph(args.plant)}
            substitutions.update({k: v for k, v in inputs.items() if f"?{k}" in text})
        for name, term in args.bind or []:
            substitutions[name] = term
        graphs = wm.graphs()
        default = [ox.NamedNode(g) for g in args.graph] if args.graph else graphs
        failure = None
        try:
            if args.format == "table":
                names, rows = wm.run_query(
                    text, substitutions, default_graph=default, named_graphs=graphs
                )
                output = format_rows(names, rows, args.full_iris) + "\n"
            else:
                output = wm.query_results(text, RESULTS_FORMATS[args.format], substitutions,
                                          default_graph=default, named_graphs=graphs).decode()
                output += "" if output.endswith("\n") else "\n"
        except QueryError as error:
            failure = f"{path}: {error}"
        except (OSError, RuntimeError, ValueError) as error:  # e.g. an allowed SERVICE failed
            failure = f"{path}: query failed: {error}"
        if failure is not None:  # raised here, so the failed query's results go first
            raise QueryError(failure)
        sys.stdout.write(output)
    return 0


def cmd_load(args: argparse.Namespace) -> int:
    if not args.store and not args.endpoint:
        raise InputError("load needs --store PATH or --endpoint URL (an in-memory load would be lost)")
    if args.plant and len(args.files) != 1:
        raise InputError("--plant names the plant of one model file: load the files one by one")
    with _open(args) as wm:
        quads: list[ox.Quad] = []
        lines: list[str] = []
        plants: dict[str, PlantLoad] = {}
        linked: set[str] = set()  # plants whose hg:model links this load writes
        for file in args.files:
            path = Path(file)
            if path.suffix == ".ttl":
                load = wm.plant_load(plant_model_path(path), args.plant)
                earlier = plants.setdefault(load.name, load)
                if earlier.model.graph != load.model.graph:
                    raise InputError(f"plant {load.name!r} would get two models, "
                                     f"{earlier.describe()} and {load.describe()}: "
                                     "load them under names of their own (--plant NAME)")
                if earlier is not load:
                    continue
                quads += load.quads
                linked |= set() if load.already_loaded else {load.name}
                lines.append(f"{load.name}: already loaded from the same model, nothing to do"
                             if load.already_loaded else f"loaded plant {load.name!r} from {path}")
            else:
                dataset = wm.dataset_quads(path)
                linked |= wm.check_plant_links(dataset)
                quads += dataset
                lines.append(f"loaded {len(dataset)} quads from {path}")
        wm.insert(quads)
        for name in sorted(linked):
            wm.prior_graph(name)  # another load under the same name may have raced this one
        for line in lines:
            print(line)
    return 0


def cmd_dump(args: argparse.Namespace) -> int:
    fmt = DUMP_FORMATS[args.format]
    output = Path(args.output) if args.output else None
    if output is not None:
        folder = output.parent
        if not folder.is_dir():
            raise InputError(f"cannot write {output}: no folder {folder} (create it first)")
        if output.is_dir():
            raise InputError(f"cannot write {output}: it is a folder (give a file name)")
        if not os.access(folder, os.W_OK):
            raise InputError(f"cannot write {output}: the folder {folder} is not writable")
    _read_store(args)
    with _open(args) as wm:
        data = wm.dump(fmt)
    if output is not None:
        try:
            output.write_bytes(data)
        except OSError as error:
            raise InputError(f"cannot write {output}: {error.strerror or error}") from None
    else:
        sys.stdout.write(data.decode())
    return 0


def cmd_graph(args: argparse.Namespace) -> int:
    from reasoner import picture
    from reasoner.output import check_writable, write_whole
    from reasoner.report import find_task

    output = None if args.out is None else check_writable(Path(args.out))
    fmt = "svg" if output is None else picture.picture_format(output)
    if fmt != "dot":
        picture.require_dot()
    _read_store(args)
    with _open(args) as wm:
        data = picture.render(picture.world_picture(wm, find_task(wm, args.task)), fmt)
    if output is None:
        sys.stdout.write(data.decode())
    else:
        write_whole(output, data)
    return 0


# The simulator's jobs: the only place the reasoner loads sim (and so pybullet), on demand.


def cmd_run(args: argparse.Namespace) -> int:
    from sim import run

    return run.cmd_run(args)


def cmd_sim(args: argparse.Namespace) -> int:
    from sim import run

    return run.cmd_sim(args)


def cmd_report(args: argparse.Namespace) -> int:
    _read_store(args)
    from sim import report

    return report.cmd_report(args)


def cmd_revisit(args: argparse.Namespace) -> int:
    from sim import revisit

    return revisit.cmd_revisit(args)


def cmd_experiment(args: argparse.Namespace) -> int:
    from sim import experiment

    return experiment.cmd_experiment(args)


def cmd_row(args: argparse.Namespace) -> int:
    from sim import fleet

    return fleet.cmd_row(args)


def cmd_rules(args: argparse.Namespace) -> int:
    return clingo_application(args.arguments)


def _version() -> str:
    try:
        return importlib.metadata.version("hypograph")
    except importlib.metadata.PackageNotFoundError:  # run from a source tree never installed
        return "(not installed)"


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="hypograph",
        description="Knowledge-driven active perception with multiple hypotheses in an RDF world model.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("validate", help="check plant models: syntax, SHACL shapes, coherence, OWL "
                                        "consistency")
    p.add_argument("files", nargs="+", metavar="FILE.ttl", help="plant models (Turtle)")
    p.add_argument("--no-owl", action="store_true", help="skip the OWL check (HermiT needs Java)")
    base = p.add_mutually_exclusive_group()
    base.add_argument("--plant", help="check as plant NAME would be loaded (default: file stem)")
    base.add_argument("--base", metavar="IRI", help="base IRI for relative IRIs (default: the plant's)")
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("query", help="run a SPARQL query file against a world model")
    p.add_argument("file", metavar="FILE.rq", nargs="?", help="the SPARQL query (or --example)")
    p.add_argument("--example", metavar="NAME",
                   help="run a shipped example query instead of a file: "
                        f"{', '.join(example_queries())}")
    _store_options(p, creates=False)
    p.add_argument("--plant", type=_plant_name, help="bind ?plant (and ?prior) to this plant")
    p.add_argument("--model", action="append", metavar="MODEL",
                   help="plant model to load into the in-memory store (default three_truss)")
    p.add_argument("--bind", action="append", metavar="VAR=VALUE", type=_binding,
                   help="bind another input: VALUE an <IRI> or a literal")
    p.add_argument("--graph", action="append", metavar="IRI", type=_iri,
                   help="default graph (repeatable; default: the union of all named graphs)")
    p.add_argument("--format", choices=["table", *RESULTS_FORMATS], default="table",
                   help="table (for people, the default) or a SPARQL 1.1 results format: json, "
                        "csv, tsv, xml (full IRIs, typed literals)")
    p.add_argument("--full-iris", action="store_true", help="print IRIs unabbreviated in a table")
    p.add_argument("--allow-service", action="store_true",
                   help="let SERVICE clauses call other endpoints over HTTP (federation; "
                        "refused by default)")
    p.add_argument("--query-timeout", type=_positive_seconds, metavar="S",
                   help="stop a query that runs past S seconds, with one line naming it "
                        "(default 10)")
    p.set_defaults(func=cmd_query)

    p = sub.add_parser("load", help="validate and load plant models or datasets into a store")
    p.add_argument("files", nargs="+", metavar="FILE",
                   help="plant models (.ttl) or datasets (.trig, .nq); all are loaded or none")
    _store_options(p)
    p.add_argument("--plant", help="plant name for a single model file (default: file stem)")
    p.set_defaults(func=cmd_load)

    p = sub.add_parser("dump", help="print the whole store with its named graphs")
    _store_options(p, creates=False)
    p.add_argument("--format", choices=list(DUMP_FORMATS), default="trig",
                   help="trig (with prefixes, the default), nquads or jsonld")
    p.add_argument("-o", "--output", metavar="FILE", help="write to FILE (default: stdout)")
    p.set_defaults(func=cmd_dump)

    p = sub.add_parser("graph", help="draw a task's world model (plant model, detections, "
                                     "hypotheses) with Graphviz, like the paper's Fig. 6")
    _store_options(p, creates=False)
    p.add_argument("--task", metavar="IRI", type=_iri,
                   help="the task (default: the newest in the store)")
    p.add_argument("--out", metavar="FILE",
                   help="write FILE.svg, .png, .html (a page holding the SVG) or .dot (the "
                        "source, no Graphviz needed); default: SVG on stdout")
    p.set_defaults(func=cmd_graph)

    p = sub.add_parser("run", help="run one episode of the active-perception task")
    p.add_argument("--scenario", metavar="FILE",
                   help="scenario TOML, or a shipped situation by name (1, 2.1, …, 4: the "
                        "paper's situations; default: 2.1)")
    p.add_argument("--episode", type=_natural("episodes are numbered from 0"), default=0,
                   metavar="I", help="episode index, from 0; its seed is the scenario's seed + I")
    p.add_argument("--seed", type=_natural("a seed is a non-negative integer"), metavar="S",
                   help="override the episode's seed, a non-negative integer (default: the "
                        "scenario's seed + episode)")
    p.add_argument("--json", action="store_true", help="print the report as one JSON object")
    _store_options(p)
    p.add_argument("--gui", action="store_true", help="show the pybullet GUI")
    p.add_argument("--save-images", metavar="DIR",
                   help="save every camera frame (RGB, 16-bit depth in mm, detections drawn, "
                        "intrinsics and pose) in a TUM RGB-D-like layout; see docs/images.md")
    p.add_argument("--html", metavar="FILE",
                   help="write the episode's report as one self-contained page (frames, "
                        "world-model picture, decisions, hypotheses, score)")
    p.add_argument("--width", type=_width, default=320,
                   help=f"image width in pixels, {IMAGE_WIDTHS[0]}..{IMAGE_WIDTHS[1]} "
                        "(height = 3/4)")
    p.add_argument("--plant", type=_plant_name,
                   help="plant name in the world model (default: the scenario's prior)")
    p.add_argument("--agent", metavar="IRI", type=_iri,
                   help="the robot or agent that runs the task (default: the user on this host, "
                        "<https://w3id.org/hypograph/agent/USER@HOST>); starting a task abandons "
                        "the agent's unfinished tasks on the plant whose runs are gone")
    p.add_argument("--max-hypotheses", type=_natural("", least=1), metavar="N",
                   help="at most N hypotheses per family; a family with more is incomplete and "
                        "the task ends undetermined (default: the world model's "
                        "hg:ReasoningBounds, else 32)")
    p.add_argument("--solve-timeout", type=_positive_seconds, metavar="S",
                   help="bound in seconds on each clingo solve; a result cut short is never "
                        "concluded from (default: the world model's hg:ReasoningBounds, else 5)")
    p.add_argument("--planner", choices=PLANNERS, default=DEFAULT_PLANNER,
                   help="how the next test is chosen: paper (Algorithm 2: a look at every truss "
                        "missing under any hypothesis, lowest first) or infogain (the look that "
                        "removes most uncertainty per unit of camera travel and viewpoints; the "
                        "region scan over the model's truss windows) (default: %(default)s)")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("report", help="print the report of a stored task, rebuilt from the world model")
    _store_options(p, creates=False)
    p.add_argument("--task", metavar="IRI", type=_iri,
                   help="the task (default: the newest in the store)")
    p.add_argument("--json", action="store_true", help="print the JSON report, as run --json")
    p.add_argument("--html", metavar="FILE",
                   help="also write the report as one self-contained page: frames saved by "
                        "run --save-images, the world-model picture, the decisions")
    p.set_defaults(func=cmd_report)

    p = sub.add_parser("revisit", help="visit one plant again and again: what a visit measured "
                                       "is what the next starts from; changes found and recorded")
    p.add_argument("--scenario", metavar="FILE", required=True,
                   help="revisit scenario TOML (a scenario plus [[visit]] tables), e.g. "
                        "sim/scenarios/revisits/three_truss_revisits.toml")
    p.add_argument("--episode", type=_natural("episodes are numbered from 0"), default=0,
                   metavar="I", help="episode index, from 0 (the first visit's seed is the "
                                     "scenario's seed + I)")
    p.add_argument("--json", action="store_true", help="print the report as one JSON object")
    _store_options(p)
    p.add_argument("--width", type=_width, default=320,
                   help=f"image width in pixels, {IMAGE_WIDTHS[0]}..{IMAGE_WIDTHS[1]} (height = 3/4)")
    p.add_argument("--planner", choices=PLANNERS, default=DEFAULT_PLANNER,
                   help="how each visit chooses its tests (as for run)")
    p.set_defaults(func=cmd_revisit)

    p = sub.add_parser("sim", help="run one skill alone on one episode of a scenario")
    p.add_argument("--scenario", metavar="FILE", required=True,
                   help="scenario TOML, or a shipped situation by name (2.1, …)")
    p.add_argument("--skill", choices=["A", "B"], default="A",
                   help="A: scan the region; B: look around one truss")
    p.add_argument("--episode", type=_natural("episodes are numbered from 0"), default=0,
                   metavar="I", help="episode index, from 0; its seed is the scenario's seed + I")
    p.add_argument("--seed", type=_natural("a seed is a non-negative integer"), metavar="S",
                   help="override the episode's seed (default: the scenario's seed + episode)")
    p.add_argument("--json", action="store_true",
                   help="print the detections and the ground truth as one JSON object")
    p.add_argument("--gui", action="store_true", help="show the pybullet GUI")
    p.add_argument("--save-images", metavar="DIR",
                   help="save every camera frame (RGB, 16-bit depth in mm, detections drawn, "
                        "intrinsics and pose) in a TUM RGB-D-like layout; see docs/images.md")
    p.add_argument("--width", type=_width, default=320,
                   help=f"image width in pixels, {IMAGE_WIDTHS[0]}..{IMAGE_WIDTHS[1]} (height = 3/4)")
    p.add_argument("--truss", help="Skill B: the model truss to look for (default: the lowest)")
    p.set_defaults(func=cmd_sim)

    p = sub.add_parser("experiment", help="Table I and Fig. 9 over the shipped situations "
                                          "(--planner paper reproduces the paper's)")
    p.add_argument("--situations", help="comma-separated situation names (default: all)")
    p.add_argument("--episodes", type=_natural("", least=1), metavar="N",
                   help="episodes per situation (default: the paper's numbers of tests)")
    p.add_argument("--jobs", type=_natural("", least=1), default=2, metavar="J",
                   help="episodes run in parallel, one process each")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the episodes on the Dask cluster of this scheduler "
                        "(tcp://HOST:8786) instead of --jobs local processes")
    p.add_argument("--out", default="results", metavar="DIR",
                   help="folder for episodes.jsonl, table1.md/.csv and the figures")
    p.add_argument("--quick", action="store_true", help="3 episodes per situation, small images")
    p.add_argument("--width", type=_width, default=320,
                   help=f"image width in pixels, {IMAGE_WIDTHS[0]}..{IMAGE_WIDTHS[1]} (height = 3/4)")
    p.add_argument("--planner", default=DEFAULT_PLANNER, metavar="P[,P]",
                   help=f"planner(s): {', '.join(PLANNERS)}; several, comma-separated, run on the "
                        "same episodes, each into OUT/PLANNER/, compared in OUT/planners.md, .csv "
                        "and .png (default: %(default)s)")
    p.add_argument("--design-time-perception", action="store_true",
                   help="perception as configured at design time (the paper's): do not split "
                        "clusters by the model's tomatoes per truss")
    p.set_defaults(func=cmd_experiment)

    p = sub.add_parser("row", help="several robots work a row of plants on one shared world model")
    p.add_argument("--scenario", metavar="FILE", required=True, help="row scenario TOML")
    p.add_argument("--robots", type=_natural("", least=1), default=2, metavar="R",
                   help="robots (local processes, or Dask tasks), each with its own world model "
                        "on the endpoint")
    p.add_argument("--endpoint", metavar="URL", type=_endpoint,
                   help="SPARQL 1.1 endpoint to share (default: an oxigraph serve started for "
                        "the run, with a temporary store, stopped after)")
    p.add_argument("--episode", type=_natural("episodes are numbered from 0"), default=0,
                   metavar="I", help="the row's episode, from 0; its seed is the row's seed + I")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run each robot as a task on a worker of its own of the Dask cluster of "
                        "this scheduler (tcp://HOST:8786) instead of a local process; every "
                        "worker must reach the endpoint: on several machines give --endpoint "
                        "of a server they all reach (without it, the run's server listens on "
                        "this machine's address toward the scheduler)")
    p.add_argument("--json", action="store_true", help="print the row report as one JSON object")
    p.add_argument("--width", type=_width, default=320,
                   help=f"image width in pixels, {IMAGE_WIDTHS[0]}..{IMAGE_WIDTHS[1]} (height = 3/4)")
    p.add_argument("--planner", choices=PLANNERS, default=DEFAULT_PLANNER,
                   help="how each task chooses its tests (as for run)")
    p.add_argument("--settle", type=_positive_seconds, default=0.05, metavar="S",
                   help="seconds a robot waits after its claim before reading the claims back "
                        "(a claim whose write took more than half of it is given up); raise it "
                        "for a server across a network")
    p.add_argument("--liveness-timeout", type=_positive_seconds, default=10.0, metavar="S",
                   help="a robot silent for longer (no heartbeat, one a second) has stopped: "
                        "another robot reclaims its plant")
    p.set_defaults(func=cmd_row)

    # No options of its own (no prefix characters): every argument, dashes included, is clingo's.
    p = sub.add_parser("rules", prefix_chars="\0", add_help=False,
                       help="the stock clingo application, to run rule files from a shell "
                            "(hypograph rules --help: clingo's options)")
    p.add_argument("arguments", nargs=argparse.REMAINDER, metavar="CLINGO_ARGUMENT",
                   help="rule and facts files, clingo options")
    p.set_defaults(func=cmd_rules)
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
    except Exception as error:  # a bug: still one line, and the traceback on request
        if os.environ.get("HYPOGRAPH_TRACEBACK"):
            raise
        print(f"hypograph: error: internal error (a bug, please report it): "
              f"{type(error).__name__}: {error} (set HYPOGRAPH_TRACEBACK=1 to see where)",
              file=sys.stderr)
        return 70


if __name__ == "__main__":
    sys.exit(main())
