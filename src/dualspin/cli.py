"""Layer 5: the ``dualspin`` command that the Snakemake rules call.

    dualspin validate-config config/config.yaml
    dualspin run STUDY CASE --config config/config.yaml --out results/STUDY/CASE.nc
    dualspin run STUDY CASE --slice SLICE.json --out ...      (what the rules use)
    dualspin reproduction --out results/reproduction.csv results/**/*.nc
    dualspin check-reproduction results/reproduction.csv [--strict]
    dualspin figure fig3|fig4 --out reports/figures/fig3 FILE.nc ...
    dualspin figure table3 --out reports/table3 results/reproduction.csv

Progress goes to standard error with timestamps; errors exit with status 2 and a
one-line message, never a traceback, and leave no output file.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
import time

from . import __version__
from . import config as cfg
from .model import ParameterError

log = logging.getLogger("dualspin")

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
    return cfg.case_slice(config, args.study, args.case)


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
    import pandas as pd

    from .paper import reference_values
    from .reproduction import failed_claims, reference_failures

    table = pd.read_csv(args.table, dtype={"expect": str, "note": str, "tolerance": str})
    table = table.fillna({"expect": "", "note": "", "tolerance": ""})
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
        raise SystemExit(1)
    computed = (table["expect"] == "reproduce") & (table["verdict"] != "pending")
    print(f"all {int(computed.sum())} computed claims expected to reproduce are within tolerance")


def cmd_figure(args) -> None:
    import pandas as pd

    from .figures import FIGURES
    from .io import read_dataset

    if args.name not in FIGURES:
        raise cfg.ConfigError(f"figure {args.name!r}: must be one of {sorted(FIGURES)}")
    if args.name == "table3":
        FIGURES["table3"](pd.read_csv(args.inputs[0]), args.out)
    else:
        FIGURES[args.name]([read_dataset(p) for p in args.inputs], args.out)
    log.info("figure %s written to %s.*", args.name, args.out)


def cmd_report(args) -> None:
    """The self-contained HTML reproduction report (``dualspin report --out FILE ...``)."""
    from .report import write_report

    if args.config_json is not None:
        config = json.loads(args.config_json)
    elif args.config is not None:
        config = cfg.load_config(args.config, args.schema)
    else:
        config = None
    try:
        write_report(args.out, args.table, args.figures, args.datasets, config)
    except ValueError as exc:           # a bad input file: one line naming it, no traceback
        print(f"dualspin report: error: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
    log.info("report written to %s (%d figures, %d outputs)", args.out, len(args.figures),
             len(args.datasets))


def cmd_validate(args) -> None:
    config = cfg.load_config(args.config, args.schema)
    cases = {s: len(b["cases"]) for s, b in config["studies"].items()}
    print(f"{args.config}: valid; feature points {sorted(config['feature_points'])}; cases {cases}")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="dualspin", description="Angular motion of dual-spin rockets in wind: studies, tables, figures.")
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


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.WARNING if args.quiet else logging.INFO,
                        format="%(asctime)s dualspin %(levelname)s %(message)s",
                        datefmt="%H:%M:%S", stream=sys.stderr)
    try:
        args.func(args)
    except (cfg.ConfigError, ParameterError, FileNotFoundError, json.JSONDecodeError) as exc:
        print(f"dualspin {args.command}: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
