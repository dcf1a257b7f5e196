"""Layer 5: the ``dualspin`` command that the Snakemake rules call.

    dualspin validate-config config/config.yaml
    dualspin run STUDY CASE --config config/config.yaml --out results/STUDY/CASE.nc
    dualspin run STUDY CASE --slice SLICE.json --out ...      (what the rules use)
    dualspin reproduction --out results/reproduction.csv results/**/*.nc
    dualspin check-reproduction results/reproduction.csv [--strict]
    dualspin figure fig3|fig4 --out reports/figures/fig3 FILE.nc ...
    dualspin figure table3 --out reports/table3 results/reproduction.csv

Progress goes to standard error with timestamps.  A mistake in the input, the
configuration or the arguments is one paragraph on standard error that names the file
(or the key or the argument), the value and what is wrong, never a traceback, and no
output file is left behind, whole or partial.

Exit status
-----------
0
    success.
1
    a check failed (``check-reproduction``: a claim deviates or is missing, a pinned
    reference result moved).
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
import signal
import sys
import time

from . import __version__
from . import config as cfg
from .io.errors import DiskFullError, InputError, Interrupted
from .model import ParameterError

log = logging.getLogger("dualspin")

#: Exit status of each outcome (see the module docstring).
EXIT_OK, EXIT_CHECK_FAILED, EXIT_USER_ERROR, EXIT_DISK_FULL = 0, 1, 2, 3

EPILOG = """exit status:
  0         success
  1         a check failed (check-reproduction)
  2         a user error: an input file missing, empty, truncated, not of its format
            or lacking a variable or column; an invalid configuration or argument
  3         an output could not be written: disk full or quota exceeded
  130, 143  interrupted by SIGINT or SIGTERM (128 + signal); no partial output is left
"""

TITLES = {
    "phase_trajectories": "Phase trajectories of the angular motion under steady wind (Fig. 3)",
    "equilibrium_branch": "Equilibrium of the angular motion versus wind speed (Fig. 4)",
    "eigenvalues": "Jacobian eigenvalues at the equilibrium under wind (Table 3)",
    "calibration": "Calibration of omitted rocket parameters against Table 3",
    "projection_sequence": "Phase trajectory projection sequence over one parameter (Figs. 6, 8-11)",
    "threshold": "Critical parameter values for divergence of the angular motion (section 4.4)",
    "hopf": "Hopf bifurcation in air density: equilibrium branch, Lyapunov coefficient, cycles",
    "critical_trajectory": "Trajectory near the static-moment threshold (Fig. 12)",
}


def _load_slice(args) -> dict:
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
    return cfg.numeric_slice(cfg.case_slice(config, args.study, args.case))


def cmd_run(args) -> None:
    from .io import write_dataset
    from .studies import STUDY_FUNCTIONS

    if args.study not in STUDY_FUNCTIONS:
        raise cfg.ConfigError(f"study {args.study!r}: must be one of {sorted(STUDY_FUNCTIONS)}")
    slice_ = _load_slice(args)
    func = STUDY_FUNCTIONS[args.study]
    t0 = time.perf_counter()
    log.info("%s/%s: start", args.study, args.case)
    ds = func(slice_, progress=lambda msg: log.info("%s/%s: %s", args.study, args.case, msg))
    write_dataset(ds, args.out, title=TITLES[args.study], config_sha256=cfg.slice_sha256(slice_),
                  command=f"dualspin run {args.study} {args.case}")
    log.info("%s/%s: wrote %s in %.1f s", args.study, args.case, args.out,
             time.perf_counter() - t0)


def cmd_reproduction(args) -> None:
    from .io import atomic_path, read_dataset
    from .reproduction import collect_claims, reproduction_table

    table = reproduction_table(collect_claims(read_dataset(p) for p in args.inputs))
    with atomic_path(args.out) as tmp:
        table.to_csv(tmp, index=False)
    counts = table["verdict"].value_counts().to_dict()
    log.info("wrote %s: %d claims %s", args.out, len(table), counts)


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
        print(f"FAILED: {len(bad)} claim(s) expected to reproduce do not: "
              f"{', '.join(bad['claim'])}", file=sys.stderr)
    if len(bad) or moved:
        raise SystemExit(EXIT_CHECK_FAILED)
    computed = (table["expect"] == "reproduce") & (table["verdict"] != "pending")
    print(f"all {int(computed.sum())} computed claims expected to reproduce are within tolerance")


def cmd_figure(args) -> None:
    from .figures import FIGURES
    from .figures.table3 import REQUIRED_COLUMNS
    from .io import read_dataset
    from .reproduction import read_table

    if args.name not in FIGURES:
        raise cfg.ConfigError(f"figure {args.name!r}: must be one of {sorted(FIGURES)}")
    if args.name == "table3":
        if len(args.inputs) != 1:
            raise InputError(f"figure table3: takes one input, the reproduction table (CSV); "
                             f"got {len(args.inputs)}: {' '.join(args.inputs)}")
        FIGURES["table3"](read_table(args.inputs[0], REQUIRED_COLUMNS), args.out)
    else:
        FIGURES[args.name]([read_dataset(p) for p in args.inputs], args.out)
    log.info("figure %s written to %s.*", args.name, args.out)


def cmd_report(args) -> None:
    """The self-contained HTML reproduction report (``dualspin report --out FILE ...``)."""
    from .report import write_report

    if args.config_json is not None:
        config = _config_json(args.config_json, args.schema)
    elif args.config is not None:
        config = cfg.load_config(args.config, args.schema)
    else:
        config = None
    write_report(args.out, args.table, args.figures, args.datasets, config)
    log.info("report written to %s (%d figures, %d outputs)", args.out, len(args.figures),
             len(args.datasets))


def _config_json(text: str, schema: str | None) -> dict:
    """The configuration given as JSON text (``--config-json``), parsed and validated."""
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
    from .cost import summary

    config = cfg.load_config(args.config, args.schema)
    cases = {s: len(b["cases"]) for s, b in config["studies"].items()}
    print(f"{args.config}: valid; feature points {sorted(config['feature_points'])}; cases {cases}")
    print(summary(config, args.schema))


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="dualspin", description="Angular motion of dual-spin rockets in wind: studies, tables, figures.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"dualspin {__version__}")
    parser.add_argument("-q", "--quiet", action="store_true", help="log warnings only")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("run", help="run one case of a study and write its NetCDF file")
    p.add_argument("study")
    p.add_argument("case")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--config", help="YAML configuration file")
    src.add_argument("--slice", help="configuration slice: JSON text or a JSON file (from the workflow)")
    p.add_argument("--schema", help="JSON schema (default: workflow/schemas/config.schema.yaml)")
    p.add_argument("--out", required=True, help="NetCDF file to write")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("reproduction", help="build the reproduction table from study outputs")
    p.add_argument("--out", required=True)
    p.add_argument("inputs", nargs="+")
    p.set_defaults(func=cmd_reproduction)

    p = sub.add_parser("check-reproduction", help="fail if an expected claim deviates")
    p.add_argument("table")
    p.add_argument("--strict", action="store_true", help="also fail on claims not computed")
    p.add_argument("--no-reference", action="store_true",
                   help="skip the pinned reference results (data/reference_values.csv)")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("figure", help="draw a paper figure from study outputs")
    p.add_argument("name")
    p.add_argument("--out", required=True, help="output path without extension")
    p.add_argument("inputs", nargs="+")
    p.set_defaults(func=cmd_figure)

    p = sub.add_parser("report", help="write the self-contained HTML reproduction report")
    p.add_argument("--out", required=True, help="HTML file to write")
    p.add_argument("--table", required=True, help="the reproduction table (CSV)")
    p.add_argument("--figures", nargs="*", default=[], help="figure images (PNG)")
    p.add_argument("--datasets", nargs="*", default=[], help="study outputs (NetCDF)")
    conf = p.add_mutually_exclusive_group()
    conf.add_argument("--config", help="YAML configuration file")
    conf.add_argument("--config-json", help="the configuration as JSON (from the workflow)")
    p.add_argument("--schema", help="JSON schema for --config")
    p.set_defaults(func=cmd_report)

    p = sub.add_parser("validate-config", help="check a configuration file")
    p.add_argument("config")
    p.add_argument("--schema")
    p.set_defaults(func=cmd_validate)
    return parser


def _fail(command: str, message: str, code: int) -> None:
    """One paragraph on standard error, then exit with ``code``."""
    print(f"dualspin {command}: error: {message}", file=sys.stderr)
    raise SystemExit(code)


def main(argv: list[str] | None = None) -> int:
    """Run the command line; 0 on success, else :class:`SystemExit` with the exit status.

    The one place where the typed errors of the readers and writers become messages:
    input and configuration errors exit 2, a full disk 3, a termination signal
    128 + its number.  Any other exception is a bug and keeps its traceback.
    """
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.WARNING if args.quiet else logging.INFO,
                        format="%(asctime)s dualspin %(levelname)s %(message)s",
                        datefmt="%H:%M:%S", stream=sys.stderr)
    try:
        args.func(args)
    except (InputError, cfg.ConfigError, ParameterError) as exc:
        _fail(args.command, str(exc), EXIT_USER_ERROR)
    except json.JSONDecodeError as exc:
        _fail(args.command, f"not valid JSON ({exc})", EXIT_USER_ERROR)
    except (FileNotFoundError, IsADirectoryError, NotADirectoryError, PermissionError) as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        _fail(args.command, f"{where}{exc.strerror or exc}", EXIT_USER_ERROR)
    except DiskFullError as exc:
        _fail(args.command, str(exc), EXIT_DISK_FULL)
    except Interrupted as exc:
        _fail(args.command, f"{exc}; the file being written was removed", 128 + exc.signum)
    except KeyboardInterrupt:
        _fail(args.command, "interrupted", 128 + signal.SIGINT)
    return EXIT_OK


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
