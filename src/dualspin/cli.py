"""Layer 5: the ``dualspin`` command that the Snakemake rules call.

    dualspin validate-config config/config.yaml
    dualspin run STUDY CASE --config config/config.yaml --out results/STUDY/CASE.nc
    dualspin run STUDY CASE --slice SLICE.json --out ...      (what the rules use)
    dualspin run monte_carlo CASE --chunk 2/4 --slice ... --out PART.nc   (one chunk)
    dualspin merge monte_carlo CASE --slice ... --out results/monte_carlo/CASE.nc PART.nc ...
    dualspin reproduction --out results/reproduction.csv results/**/*.nc
    dualspin check-reproduction results/reproduction.csv [--strict]
    dualspin figure fig3|fig4 --out reports/figures/fig3 FILE.nc ...
    dualspin figure table3 --out reports/table3 results/reproduction.csv
    dualspin kernels rocket --out results/kernels/rocket.CODE.txt

Every command that makes something ends with one line on standard output: what it
made, its key result (a study's first claim) and its wall time.  With ``--log FILE``
(what the rules use) the details (the study's progress, timestamps) go to that file and
standard error carries only what a person waiting must see: that the integration
kernels are being compiled (once per machine) and how long it took, warnings and
errors (:mod:`dualspin.console`).  Without it the details go to standard error,
among them that the kernels were loaded from the cache.  A study run by hand in a
terminal shows a progress bar with the time left instead (``--progress`` forces it,
``--no-progress`` turns it off; never with ``--log`` unless asked for).

A mistake in the input, the configuration or the arguments is one paragraph on
standard error that names the file (or the key or the argument), the value and what is
wrong, never a traceback, and no output file is left behind, whole or partial; with a
log file the paragraph ends with ``see FILE``, where it is kept too.

Exit status
-----------
0
    success.
1
    a check failed (``check-reproduction``: a claim deviates or is missing, a pinned
    reference result moved); or an unexpected error, which is a bug: its traceback is
    on standard error, or with ``--log`` in the log file.
2
    a user error: an input file that is missing, empty, truncated, not of its format or
    lacks a variable or column its reader needs; an invalid configuration or argument.
3
    an output could not be written because the disk is full or the quota is spent.
130, 143
    interrupted by SIGINT or SIGTERM (128 + the signal number); a file being written
    is removed.

:func:`main` returns 0 on success and raises :class:`SystemExit` with one of the other
codes, as :mod:`argparse` does for a malformed command line.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import signal
import sys
import time

from . import __version__, console, jobserver

# The command line is built and parsed before anything heavy is imported: each command
# imports what it needs (NumPy and the configuration in main, the studies, xarray,
# Numba, Matplotlib in the command that uses them), so that ``dualspin --help`` and a
# malformed command line cost no scientific import, and a job of the workflow pays for
# its own imports only.

log = logging.getLogger("dualspin")

#: Exit status of each outcome (see the module docstring).
EXIT_OK, EXIT_CHECK_FAILED, EXIT_USER_ERROR, EXIT_DISK_FULL = 0, 1, 2, 3

EPILOG = """exit status:
  0         success
  1         a check failed (check-reproduction), or an unexpected error (a bug: its
            traceback is on standard error or, with --log, in the log file)
  2         a user error: an input file missing, empty, truncated, not of its format
            or lacking a variable or column; an invalid configuration or argument
  3         an output could not be written: disk full or quota exceeded
  130, 143  interrupted by SIGINT or SIGTERM (128 + signal); no partial output is left
"""


def _load_slice(args) -> dict:
    from . import case_inputs
    from . import config as cfg

    if args.slice is not None:
        # JSON text, or the path of a JSON file (what the workflow writes)
        text = args.slice
        if not text.lstrip().startswith("{"):
            with open(text, encoding="utf-8") as fh:
                text = fh.read()
        slice_ = json.loads(text)
        if slice_.get("study", {}).get("name") != args.study or \
                slice_["study"].get("case") != args.case:
            raise cfg.ConfigError(f"--slice is for {slice_.get('study', {}).get('name')!r}/"
                                  f"{slice_.get('study', {}).get('case')!r}, not "
                                  f"{args.study!r}/{args.case!r}")
        return slice_
    config = cfg.load_config(args.config, args.schema)
    # the same slice the workflow hands the job, so both record the same config_sha256
    return case_inputs.numeric_slice(case_inputs.case_slice(config, args.study, args.case))


def _trajectory_seconds(slice_: dict) -> float | None:
    """The estimate (:mod:`dualspin.cost`) of the simulated time one job integrates [s].

    An upper bound; None where the study integrates nothing or the estimate cannot be
    made (it only sizes the progress bar).
    """
    from .cost import estimate

    study = slice_["study"]
    config = {key: value for key, value in slice_.items() if key != "study"}
    config["studies"] = {study["name"]: {**study["settings"],
                                         "cases": {study["case"]: study["spec"]}}}
    try:
        cases = estimate(config).cases
    except (KeyError, TypeError, ValueError):
        return None
    return cases[0].trajectory_seconds if cases else None


def _progress_bar_wanted(args) -> bool:
    """``--progress``/``--no-progress``, else a bar when standard error is a terminal and
    no log file takes the details."""
    if getattr(args, "progress", None) is not None:
        return args.progress
    return getattr(args, "log", None) is None and sys.stderr.isatty()


def _done(args, what: str) -> None:
    """The command's one line on standard output (and in the log)."""
    line = console.done_line(_label(args), what, time.perf_counter() - args.start)
    log.info("%s", line, extra={"console": False})
    print(line, flush=True)


def _chunk(args, study) -> tuple[int, int] | None:
    """``--chunk K/N`` as (K − 1, N), checked against the study (chunked or not)."""
    from . import case_inputs

    if args.chunk is None:
        return None
    if not study.merges:
        raise case_inputs.ConfigError(f"--chunk {args.chunk}: study {args.study!r} is not split "
                                      "into chunks")
    try:
        k, n = (int(part) for part in args.chunk.split("/"))
    except ValueError:
        k = n = 0
    if not 1 <= k <= n:
        raise case_inputs.ConfigError(f"--chunk {args.chunk!r}: must be K/N with 1 <= K <= N")
    return k - 1, n


def _study(args):
    from . import case_inputs
    from .studies import STUDY_FUNCTIONS
    from .studies.catalog import study_catalog

    if args.study not in STUDY_FUNCTIONS:
        raise case_inputs.ConfigError(f"study {args.study!r}: must be one of {sorted(STUDY_FUNCTIONS)}")
    return study_catalog()[args.study]


def cmd_run(args) -> None:
    from . import case_inputs
    from .io import write_dataset
    from .studies import STUDY_FUNCTIONS

    study = _study(args)
    chunk = _chunk(args, study)
    slice_ = _load_slice(args)
    func = STUDY_FUNCTIONS[args.study]
    label = _label(args)
    wanted = args.progress_bar
    total = _trajectory_seconds(slice_) if wanted and chunk is None else None
    log.info("%s: start", label)
    with console.ProgressBar(label, total, enabled=wanted) as bar:
        def progress(msg: str) -> None:
            log.info("%s: %s", label, msg)
            bar.message(msg)

        ds = (func(slice_, progress=progress) if chunk is None
              else func(slice_, progress=progress, chunk=chunk))
    part = "" if chunk is None else f" --chunk {chunk[0] + 1}/{chunk[1]}"
    write_dataset(ds, args.out, title=study.title,
                  config_sha256=case_inputs.slice_sha256(slice_),
                  command=f"dualspin run {args.study} {args.case}{part}")
    log.info("%s: wrote %s", label, args.out)
    _done(args, console.result_summary(ds) if chunk is None
          else f"{args.out}, chunk {chunk[0] + 1} of {chunk[1]}")


def cmd_merge(args) -> None:
    """Merge the chunks of a chunked study's case into its result."""
    import importlib

    from . import case_inputs
    from .io import read_dataset, write_dataset
    from .io.errors import InputError

    study = _study(args)
    if not study.merges:
        raise case_inputs.ConfigError(f"study {args.study!r}: is not split into chunks (nothing "
                                      "to merge)")
    slice_ = _load_slice(args)
    sha = case_inputs.slice_sha256(slice_)
    parts = []
    for path in args.inputs:
        ds = read_dataset(path)
        if ds.attrs.get("config_sha256") != sha:
            raise InputError(f"{path}: a chunk of another configuration (config_sha256 "
                             f"{ds.attrs.get('config_sha256')!r}, this slice's is {sha!r})")
        parts.append(ds)
    merge = getattr(importlib.import_module(study.module), study.merges)
    try:
        ds = merge(slice_, parts, progress=lambda msg: log.info("%s: %s", _label(args), msg))
    except ValueError as exc:
        raise InputError(f"merge {args.study}/{args.case}: {exc}") from None
    write_dataset(ds, args.out, title=study.title, config_sha256=sha,
                  command=f"dualspin merge {args.study} {args.case}")
    _done(args, console.result_summary(ds) + f" (from {len(parts)} chunks)")


def cmd_reproduction(args) -> None:
    from .io import atomic_path, read_dataset
    from .reproduction import collect_claims, reproduction_table

    table = reproduction_table(collect_claims(read_dataset(p) for p in args.inputs))
    with atomic_path(args.out) as tmp:
        table.to_csv(tmp, index=False)
    counts = table["verdict"].value_counts()
    _done(args, f"{args.out}, {len(table)} claims from {len(args.inputs)} outputs: "
                + ", ".join(f"{int(n)} {verdict}" for verdict, n in counts.items()))


def cmd_check(args) -> None:
    from .paper import reference_values
    from .reproduction import CHECK_COLUMNS, failed_claims, read_table, reference_failures

    table = read_table(args.table, CHECK_COLUMNS)
    bad = failed_claims(table, strict=args.strict)
    pending = table[table["verdict"] == "pending"]
    for _, row in table[table["expect"] == "reproduce"].iterrows():
        print(f"{row['verdict']:>10}  {row['claim']:<32} paper {row['paper']!s:>8}  "
              f"reproduced {row['reproduced']:.6g}  ({row['tolerance']})")
    if len(pending):
        print(f"{len(pending)} claim(s) not computed yet: {', '.join(pending['claim'])}")
    moved = [] if args.no_reference else reference_failures(table, reference_values())
    if not args.no_reference:
        print(f"{len(reference_values()) - len(moved)} of {len(reference_values())} pinned "
              f"reference results unchanged")
    for msg in moved:
        print(f"REGRESSION: {msg}", file=sys.stderr)
    if len(bad):
        print(f"FAILED: {len(bad)} claim(s) expected to reproduce or hold do not: "
              f"{', '.join(bad['claim'])}", file=sys.stderr)
    if len(bad) or moved:
        raise SystemExit(EXIT_CHECK_FAILED)
    computed = (table["expect"] == "reproduce") & (table["verdict"] != "pending")
    print(f"all {int(computed.sum())} computed claims expected to reproduce are within tolerance")


def cmd_figure(args) -> None:
    from . import config as cfg
    from .figures import FIGURES
    from .io.errors import InputError

    if args.name not in FIGURES:
        raise cfg.ConfigError(f"figure {args.name!r}: must be one of {sorted(FIGURES)}")
    if args.name == "table3":
        from .figures.table3 import REQUIRED_COLUMNS
        from .reproduction import read_table

        if len(args.inputs) != 1:
            raise InputError(f"figure table3: takes one input, the reproduction table (CSV); "
                             f"got {len(args.inputs)}: {' '.join(args.inputs)}")
        table = read_table(args.inputs[0], REQUIRED_COLUMNS)
        FIGURES["table3"](table, args.out)
        _done(args, f"{args.out}.{{csv,md,png,svg}} from {len(table)} claims")
    else:
        from .io import read_dataset

        FIGURES[args.name]([read_dataset(p) for p in args.inputs], args.out)
        _done(args, f"{args.out}.{{png,svg}} from {len(args.inputs)} study outputs")


def cmd_report(args) -> None:
    """The self-contained HTML reproduction report (``dualspin report --out FILE ...``)."""
    from . import config as cfg
    from .report import write_report

    if args.config_json is not None:
        config = _config_json(args.config_json, args.schema)
    elif args.config is not None:
        config = cfg.load_config(args.config, args.schema)
    else:
        config = None
    write_report(args.out, args.table, args.figures, args.datasets, config)
    _done(args, f"{args.out} ({len(args.figures)} figures, {len(args.datasets)} study outputs)")


def cmd_kernels(args) -> None:
    """Compile one integration driver of the studies, or load it from Numba's cache; with
    ``--out``, write its stamp, the file the workflow's study jobs that use it wait for."""
    from . import config as cfg
    from .io import atomic_path
    from .studies.kernels import KERNELS, warm_up

    if args.name not in KERNELS:
        raise cfg.ConfigError(f"kernel {args.name!r}: must be one of {', '.join(KERNELS)}")
    kernel = KERNELS[args.name]
    done = warm_up(args.name)
    how = {"compiled": f"compiled ({done.seconds:.1f} s)",
           "loaded": f"loaded from the cache ({done.seconds:.1f} s)",
           "ready": "ready"}[done.how]
    log.info("%s: %s", _label(args), how)
    if args.out is not None:
        text = f"kernel: {args.name}\ndriver: {kernel.describe()}\nwarm-up: {how}\n"
        with atomic_path(args.out) as tmp:
            tmp.write_text(text, encoding="utf-8")
    _done(args, f"{args.out}, {how}" if args.out is not None else how)


def _config_json(text: str, schema: str | None) -> dict:
    """The configuration given as JSON text (``--config-json``), parsed and validated."""
    from . import config as cfg

    try:
        config = json.loads(text)
    except json.JSONDecodeError as exc:
        raise cfg.ConfigError(f"--config-json: not valid JSON ({exc})") from None
    try:
        return cfg.validate(config, schema)
    except cfg.ConfigError as exc:
        raise cfg.ConfigError(f"--config-json: {exc}") from None


def cmd_validate(args) -> None:
    """Check a configuration and print what it would cost (``dualspin.cost``)."""
    from . import config as cfg
    from .cost import summary

    config = cfg.load_config(args.config, args.schema)
    cases = {s: len(b["cases"]) for s, b in config["studies"].items()}
    print(f"{args.config}: valid; feature points {sorted(config['feature_points'])}; cases {cases}")
    print(summary(config, args.schema))


#: Width of the one-line purposes in the help [characters].
_PURPOSE_WIDTH = 78


def _one_line(text: str) -> str:
    """A text as one line of at most :data:`_PURPOSE_WIDTH` characters."""
    text = " ".join(text.replace("``", "").split())
    if len(text) <= _PURPOSE_WIDTH:
        return text
    return text[:_PURPOSE_WIDTH - 1].rsplit(" ", 1)[0] + "…"


def study_purposes() -> dict[str, str]:
    """Every study the command runs, with its one-line purpose (its declared title)."""
    from .studies.catalog import study_catalog

    return {name: _one_line(decl.title) for name, decl in study_catalog().items()}


def kernel_purposes() -> dict[str, str]:
    """Every integration driver ``dualspin kernels`` compiles, with what it integrates."""
    from .studies.kernels import KERNELS

    return {name: _one_line(kernel.describe()) for name, kernel in KERNELS.items()}


def figure_purposes() -> dict[str, str]:
    """Every figure and table the command draws, with the first paragraph of its docstring
    as its purpose (less the files it writes, which all figures share)."""
    import inspect

    from .figures import FIGURES

    out = {}
    for name, function in FIGURES.items():
        text = (inspect.getdoc(function) or "").split("\n\n")[0]
        out[name] = _one_line(text.split(" Writes ")[0])
    return out


def _listing(title: str, purposes: dict[str, str]) -> str:
    width = max(len(name) for name in purposes) + 2
    return "\n".join([f"{title}:"] + [f"  {name:<{width}}{text}" for name, text in purposes.items()])


class _Parser(argparse.ArgumentParser):
    """A parser whose epilog is put together only when the help is shown (listing the
    studies and figures imports them: numba and matplotlib, seconds a job need not pay)."""

    def __init__(self, *args, listings: tuple[str, ...] = (), **kwargs):
        kwargs.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)
        kwargs.setdefault("epilog", EPILOG)
        super().__init__(*args, **kwargs)
        self.listings = listings

    def format_help(self) -> str:
        parts = {"studies": lambda: _listing("studies (dualspin run STUDY CASE)", study_purposes()),
                 "figures": lambda: _listing("figures and tables (dualspin figure NAME)",
                                             figure_purposes()),
                 "kernels": lambda: _listing("integration kernels (dualspin kernels NAME)",
                                             kernel_purposes())}
        self.epilog = "\n\n".join([parts[k]() for k in self.listings] + [EPILOG])
        return super().format_help()


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="dualspin",
        description="Angular motion of dual-spin rockets in wind: studies, tables, figures.\n\n"
                    "Each command that makes something prints one line: what it made, its key "
                    "result\nand its wall time. The details go to standard error, or with "
                    "--log FILE to that file.",
        listings=("studies", "figures"))
    parser.add_argument("--version", action="version", version=f"dualspin {__version__}")
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="show only warnings and errors on standard error (a log file still "
                             "gets everything)")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    logged = argparse.ArgumentParser(add_help=False)
    logged.add_argument("--log", metavar="FILE",
                        help="write the details (progress, timestamps, an error's traceback) to "
                             "FILE instead of standard error, which then shows only notices, "
                             "warnings and errors")

    p = sub.add_parser("run", parents=[logged], listings=("studies",),
                       help="run one case of a study and write its NetCDF file",
                       description="Run one case of a study and write its NetCDF file; print "
                                   "the key result (the study's first claim) and the wall time.")
    p.add_argument("study", help="the study: one of those listed below")
    p.add_argument("case", help="a case of that study in the configuration "
                                "(studies.STUDY.cases)")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--config", help="YAML configuration file")
    src.add_argument("--slice", help="configuration slice: JSON text or a JSON file (from the workflow)")
    p.add_argument("--schema", help="JSON schema (default: workflow/schemas/config.schema.yaml)")
    p.add_argument("--out", required=True, help="NetCDF file to write")
    p.add_argument("--progress", action="store_true", default=None,
                   help="show a progress bar with the time left on standard error (the default "
                        "when standard error is a terminal and there is no --log)")
    p.add_argument("--no-progress", dest="progress", action="store_false",
                   help="never show the progress bar")
    p.add_argument("--chunk", metavar="K/N",
                   help="a chunked study only: run its K-th of N parts (1 <= K <= N), for "
                        "`dualspin merge`")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("merge", parents=[logged],
                       help="merge the chunks of a chunked study's case (monte_carlo)")
    p.add_argument("study", help="the study")
    p.add_argument("case", help="its case")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--config", help="YAML configuration file")
    src.add_argument("--slice", help="configuration slice: JSON text or a JSON file")
    p.add_argument("--schema", help="JSON schema (default: workflow/schemas/config.schema.yaml)")
    p.add_argument("--out", required=True, help="NetCDF file to write")
    p.add_argument("inputs", nargs="+", help="the chunks (NetCDF, from `dualspin run --chunk`)")
    p.set_defaults(func=cmd_merge)

    p = sub.add_parser("reproduction", parents=[logged],
                       help="build the reproduction table from study outputs",
                       description="Merge the claims of the study outputs with the paper's "
                                   "values into the reproduction table (CSV).")
    p.add_argument("--out", required=True, help="CSV file to write")
    p.add_argument("inputs", nargs="+", help="study outputs (NetCDF)")
    p.set_defaults(func=cmd_reproduction)

    p = sub.add_parser("check-reproduction", help="fail if an expected claim deviates",
                       description="Exit 1 if a claim the model is expected to reproduce is "
                                   "outside its tolerance, or a pinned reference result moved.")
    p.add_argument("table", help="the reproduction table (CSV)")
    p.add_argument("--strict", action="store_true",
                   help="also fail on claims not computed and on failed checks that are not "
                        "the paper's (a model's Hopf point against its closed form)")
    p.add_argument("--no-reference", action="store_true",
                   help="skip the pinned reference results (data/reference_values.csv)")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("figure", parents=[logged], listings=("figures",),
                       help="draw a paper figure from study outputs",
                       description="Draw one figure (PNG and SVG) from study outputs, or Table 3 "
                                   "from the reproduction table.")
    p.add_argument("name", help="the figure: one of those listed below")
    p.add_argument("--out", required=True, help="output path without extension")
    p.add_argument("inputs", nargs="+",
                   help="study outputs (NetCDF); for table3 the reproduction table (CSV)")
    p.set_defaults(func=cmd_figure)

    p = sub.add_parser("report", parents=[logged],
                       help="write the self-contained HTML reproduction report",
                       description="Write the reproduction report as one self-contained HTML "
                                   "file.")
    p.add_argument("--out", required=True, help="HTML file to write")
    p.add_argument("--table", required=True, help="the reproduction table (CSV)")
    p.add_argument("--figures", nargs="*", default=[], help="figure images (PNG)")
    p.add_argument("--datasets", nargs="*", default=[], help="study outputs (NetCDF)")
    conf = p.add_mutually_exclusive_group()
    conf.add_argument("--config", help="YAML configuration file")
    conf.add_argument("--config-json", help="the configuration as JSON (from the workflow)")
    p.add_argument("--schema", help="JSON schema for --config")
    p.set_defaults(func=cmd_report)

    p = sub.add_parser("kernels", parents=[logged], listings=("kernels",),
                       help="compile an integration kernel of the studies (once per machine)",
                       description="Compile the integration driver NAME of the studies, or "
                                   "load it from Numba's cache, so that the jobs using it do "
                                   "not compile it; --out writes a stamp file when done.")
    p.add_argument("name", help="the driver: one of those listed below")
    p.add_argument("--out", help="stamp file to write when the driver is ready")
    p.set_defaults(func=cmd_kernels)

    p = sub.add_parser("validate-config", help="check a configuration file",
                       description="Check a configuration file and print what it would cost.")
    p.add_argument("config", help="YAML configuration file")
    p.add_argument("--schema", help="JSON schema (default: workflow/schemas/config.schema.yaml)")
    p.set_defaults(func=cmd_validate)
    return parser


def _label(args) -> str:
    """How the command names itself on the console: ``study/case``, a figure's name, ..."""
    if args.command == "run":
        chunk = f" {args.chunk}" if getattr(args, "chunk", None) else ""
        return f"{args.study}/{args.case}{chunk}"
    if args.command == "merge":
        return f"merge {args.study}/{args.case}"
    if args.command == "figure":
        return args.name
    if args.command == "kernels":
        return f"kernels/{args.name}"
    return args.command


def _fail(command: str, message: str, code: int) -> None:
    """One paragraph on standard error (pointing to the log file, if any), then exit.

    ``command`` is the subcommand, with the job it ran (``run study/case``, ``figure
    fig3``) so that a failure among parallel jobs names its own.
    """
    where = console.log_file()
    log.error("%s", message, extra={"console": False})
    print(f"dualspin {command}: error: {message}" + (f"\nsee {where}" if where else ""),
          file=sys.stderr)
    raise SystemExit(code)


def _job(args) -> str:
    """The subcommand and, for ``run``, ``figure`` and ``kernels``, what it makes:
    ``run study/case``, ``kernels rocket``."""
    if args.command == "kernels":
        return f"kernels {args.name}"
    return f"{args.command} {_label(args)}" if args.command in ("run", "figure") else args.command


def main(argv: list[str] | None = None) -> int:
    """Run the command line; 0 on success, else :class:`SystemExit` with the exit status.

    The one place where the typed errors of the readers and writers become messages:
    input and configuration errors exit 2, a full disk 3, a termination signal
    128 + its number.  Any other exception is a bug: it keeps its traceback, on
    standard error or, with ``--log``, in the log file (exit status 1).
    """
    start = time.perf_counter()
    if argv is None and os.environ.get(jobserver.SOCKET_ENV):
        # A job of a workflow run with a job server: run in a forked copy of it.
        status = jobserver.delegate(sys.argv[1:])
        if status is not None:
            if status:
                raise SystemExit(status)
            return EXIT_OK
    args = build_parser().parse_args(argv)
    args.start = start
    args.progress_bar = _progress_bar_wanted(args)
    try:
        console.configure_logging(label=_label(args), log_path=getattr(args, "log", None),
                                  quiet=args.quiet,
                                  details_to_console=(getattr(args, "log", None) is None
                                                      and not args.progress_bar))
    except OSError as exc:
        print(f"dualspin {args.command}: error: --log {args.log}: cannot be written "
              f"({exc.strerror or exc})", file=sys.stderr)
        raise SystemExit(EXIT_USER_ERROR) from None
    # What every command needs, and the errors that become messages.
    from .config import ConfigError
    from .io.errors import DiskFullError, InputError, Interrupted
    from .model import ParameterError

    try:
        args.func(args)
    except (InputError, ConfigError, ParameterError) as exc:
        _fail(_job(args), str(exc), EXIT_USER_ERROR)
    except json.JSONDecodeError as exc:
        _fail(_job(args), f"not valid JSON ({exc})", EXIT_USER_ERROR)
    except (FileNotFoundError, IsADirectoryError, NotADirectoryError, PermissionError) as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        _fail(_job(args), f"{where}{exc.strerror or exc}", EXIT_USER_ERROR)
    except DiskFullError as exc:
        _fail(_job(args), str(exc), EXIT_DISK_FULL)
    except Interrupted as exc:
        _fail(_job(args), f"{exc}; the file being written was removed", 128 + exc.signum)
    except KeyboardInterrupt:
        _fail(_job(args), "interrupted", 128 + signal.SIGINT)
    except Exception as exc:
        if console.log_file() is None:
            raise
        log.exception("unexpected error", extra={"console": False})
        _fail(_job(args), f"unexpected error (a bug): {type(exc).__name__}: {exc}; the "
                            "traceback is in the log", EXIT_CHECK_FAILED)
    return EXIT_OK


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
