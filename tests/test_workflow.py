"""Snakemake end to end on a tiny configuration, in a temporary directory.

Every Snakemake run here imports a copy of the package taken when the session's first
workflow test starts (``PYTHONPATH``), and the rerun tests start from a copy of the tiny
configuration, so that what they compare is one fixed tree, and a test may edit its own
copy of a module.  The fixtures ``tiny``, ``package`` and ``tiny_run`` are in
``conftest.py``, shared with the tests of the run's outputs (``test_cf.py``).
"""

from __future__ import annotations

import copy
import json
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

from dualspin import case_inputs
from dualspin import config as cfg
from dualspin import cost
from dualspin.io import read_dataset
from dualspin.studies.kernels import kernels_for
from workflow_run import ROOT, TINY
from workflow_run import run_snakemake as _snakemake

TINY_JOBS = {(study, case) for study, block in yaml.safe_load(TINY.read_text())["studies"].items()
             for case in block["cases"]}
#: The rules that draw what the tiny configuration has cases for: the one figure rule, and
#: Table 3's.
TINY_FIGURE_RULES = {"figure", "table3_comparison"}
#: What one changed result of eigenvalues/fp2_wy40 reruns: its job and what reads it.
EIGENVALUE_RERUN = {"run_study": 1, "reproduction_table": 1, "table3_comparison": 1,
                    "html_report": 1, "all": 1}

pytestmark = pytest.mark.workflow


def _drivers(config_path: Path) -> set[str]:
    """The integration drivers the cases of a configuration integrate with."""
    config = cfg.load_config(config_path)
    return {name for study, block in config["studies"].items()
            for spec in block["cases"].values() for name in kernels_for(study, spec)}


def _job_counts(out: str) -> dict[str, int]:
    """``{rule: jobs}`` from Snakemake's job statistics table."""
    counts = {}
    for line in out.splitlines():
        words = line.split()
        if len(words) == 2 and words[1].isdigit() and not words[0].endswith(":") \
                and words[0] != "total":
            counts[words[0]] = int(words[1])
    return counts


def _shell_commands(out: str) -> list[str]:
    return [line.removeprefix("Shell command: ") for line in out.splitlines()
            if line.startswith("Shell command: ")]


def _copy_run(run: Path, tmp_path: Path) -> Path:
    """A copy of a finished run (outputs, slices, Snakemake's records, modification times)."""
    return Path(shutil.copytree(run, tmp_path / "run", symlinks=True))


def _edited_config(base: Path, tmp_path: Path, edit) -> Path:
    config = yaml.safe_load(base.read_text())
    edit(config)
    path = tmp_path / "edited.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


def test_every_job_writes_its_netcdf_with_provenance(tiny_run):
    files = sorted((tiny_run / "results").glob("*/*.nc"))
    assert [f.parent.name for f in files] == ["calibration", "critical_trajectory", "eigenvalues",
                                              "equilibrium_branch", "hopf", "phase_trajectories",
                                              "projection_sequence", "threshold"]
    for f in files:
        ds = read_dataset(f)
        assert len(ds.attrs["config_sha256"]) == 64
        assert "dualspin" in ds.attrs["source"]
        for name, var in ds.variables.items():
            assert "units" in var.attrs and "long_name" in var.attrs, (f.name, name)


def test_each_job_reads_and_records_its_numeric_slice(tiny_run, tiny):
    config = cfg.load_config(tiny)
    for study, case in sorted(TINY_JOBS):
        text = (tiny_run / "results" / "slices" / study / f"{case}.json").read_text()
        slice_ = json.loads(text)
        assert slice_ == case_inputs.numeric_slice(case_inputs.case_slice(config, study, case))
        for word in ('"provenance"', '"source"', '"description"'):
            assert word not in text, (study, case, word)
        ds = read_dataset(tiny_run / "results" / study / f"{case}.nc")
        assert ds.attrs["config_sha256"] == case_inputs.slice_sha256(slice_), (study, case)


def test_reproduction_table_and_figures_are_made(tiny_run):
    table = pd.read_csv(tiny_run / "results" / "reproduction.csv")
    row = table.set_index("claim").loc["eig.fp2.wy40.mode1.im"]
    assert row["verdict"] == "reproduced"
    for name in ("reports/figures/fig3.png", "reports/figures/fig4.svg", "reports/table3.md",
                 "reports/figures/fig7.png", "reports/figures/fig10.png",
                 "reports/figures/fig12.svg", "reports/figures/hopf.png", "reports/report.html"):
        assert (tiny_run / name).stat().st_size > 0, name


def test_nothing_reruns_when_nothing_changed(tiny_run, tiny, package):
    proc = _snakemake(tiny_run, tiny, "-n", package=package)
    assert proc.returncode == 0
    assert "Nothing to be done" in proc.stdout + proc.stderr


def test_comments_rerun_nothing_and_code_reruns_only_its_jobs(tiny_run, tiny, package, tmp_path):
    run = _copy_run(tiny_run, tmp_path)
    edited = Path(shutil.copytree(package, tmp_path / "package"))
    style = edited / "dualspin" / "figures" / "style.py"
    text = style.read_text()
    # Comments, blank lines and a docstring edit: the code is the same.
    style.write_text("# Shared by every figure.\n\n" + text.replace('"""', '"""Figure style. ', 1)
                     + "\n\n# The style ends here.\n")
    proc = _snakemake(run, tiny, "-n", package=edited)
    assert proc.returncode == 0, proc.stderr[-4000:]
    assert "Nothing to be done" in proc.stdout + proc.stderr, proc.stdout[-4000:]
    # A change to what the code does: every figure reruns (they all use the style), no
    # simulation, no reproduction table.
    style.write_text(text + "\nCOLUMN_WIDTH = COLUMN_WIDTH + 0.5\n")
    proc = _snakemake(run, tiny, "-n", "--quiet", "rules", package=edited)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    assert set(_job_counts(out)) == TINY_FIGURE_RULES | {"html_report", "all"}, out


def test_source_texts_rerun_no_simulation(tiny_run, tiny, package, tmp_path):
    def edit(config):
        config["feature_points"]["FP2"]["density"]["source"] = "Table 1, rho at the apex"
        config["feature_points"]["FP2"]["description"] = "apex of the trajectory"
        config["rocket"]["mass"]["provenance"] = "assumed"
        config["initial_state"]["delta1"]["source"] = "docs/model.md"

    proc = _snakemake(_copy_run(tiny_run, tmp_path), _edited_config(tiny, tmp_path, edit), "-n",
                      "--quiet", "rules", package=package)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    # The report shows every value's provenance and source, so it alone is redone.
    assert _job_counts(out) == {"html_report": 1, "all": 1}, out


def test_a_number_edit_reruns_only_its_job(tiny_run, tiny, package, tmp_path):
    def edit(config):
        config["studies"]["eigenvalues"]["cases"]["fp2_wy40"]["wz2"] = 1.0

    run, changed = _copy_run(tiny_run, tmp_path), _edited_config(tiny, tmp_path, edit)
    proc = _snakemake(run, changed, "-n", "--quiet", "rules", package=package)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    assert _job_counts(out) == EIGENVALUE_RERUN, out
    # Run that job: only its slice file is rewritten, and its result records it.
    slices = {p: p.stat().st_mtime_ns for p in (run / "results" / "slices").glob("*/*.json")}
    target = "results/eigenvalues/fp2_wy40.nc"
    proc = _snakemake(run, changed, target, package=package)
    assert proc.returncode == 0, proc.stderr[-4000:]
    own = run / "results" / "slices" / "eigenvalues" / "fp2_wy40.json"
    moved = {p for p, mtime in slices.items() if p.stat().st_mtime_ns != mtime}
    assert moved == {own}
    slice_ = json.loads(own.read_text())
    assert slice_["study"]["spec"]["wz2"] == 1.0
    assert read_dataset(run / target).attrs["config_sha256"] == case_inputs.slice_sha256(slice_)
    proc = _snakemake(run, changed, "-n", "--quiet", "rules", package=package)
    rest = dict(EIGENVALUE_RERUN)
    del rest["run_study"]
    assert _job_counts(proc.stdout + proc.stderr) == rest, proc.stdout + proc.stderr


def test_a_deleted_result_is_rebuilt_from_its_slice(tiny_run, tiny, package, tmp_path):
    run = _copy_run(tiny_run, tmp_path)
    (run / "results" / "eigenvalues" / "fp2_wy40.nc").unlink()
    proc = _snakemake(run, tiny, "-n", "-p", package=package)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    assert _job_counts(out) == EIGENVALUE_RERUN, out
    runs = [c for c in _shell_commands(out) if "dualspin run" in c]
    assert len(runs) == 1 and "--slice results/slices/eigenvalues/fp2_wy40.json" in runs[0], runs


def test_each_driver_is_compiled_by_its_own_job_and_no_study_job_compiles(tiny_run, tiny):
    stamps = sorted((tiny_run / "results" / "kernels").glob("*.txt"))
    assert {p.name.split(".")[0] for p in stamps} == _drivers(tiny) != set()
    for stamp in stamps:
        log = tiny_run / "results" / "logs" / "kernels" / stamp.with_suffix(".log").name
        assert re.search(r"(compiled|loaded) integration kernels for ", log.read_text()), stamp
    for study, case in TINY_JOBS:
        log = (tiny_run / "results" / "logs" / study / f"{case}.log").read_text()
        assert "compiling integration kernels" not in log, (study, case, log)
        assert "compiled integration kernels" not in log, (study, case, log)


def test_an_edit_to_the_compiled_model_readies_its_drivers_again_first(tiny_run, tiny, package,
                                                                        tmp_path):
    run = _copy_run(tiny_run, tmp_path)
    edited = Path(shutil.copytree(package, tmp_path / "package"))
    compiled = edited / "dualspin" / "model" / "compiled.py"
    compiled.write_text(compiled.read_text() + "\n_UNUSED_SLOT = -1\n")
    proc = _snakemake(run, tiny, "-n", "--quiet", "rules", package=edited)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    counts = _job_counts(out)
    assert counts["compile_kernels"] == len(_drivers(tiny)), out
    assert counts["run_study"] == len(TINY_JOBS), out   # every study's code includes the model


def test_drivers_start_first_then_the_studies_longest_first(tmp_path, tiny, package):
    proc = _snakemake(tmp_path, tiny, "-n", package=package)
    assert proc.returncode == 0, proc.stderr[-4000:]
    priority = {}
    for block in re.split(r"\n(?=(?:local)?rule \w+:)", proc.stdout):
        rule = re.match(r"(?:local)?rule (\w+):", block)
        if rule is None:
            continue
        wildcards = re.search(r"^\s+wildcards: (.*)$", block, re.M)
        level = re.search(r"^\s+priority: (\S+)$", block, re.M)
        key = (rule[1], wildcards[1] if wildcards else "")
        priority[key] = float(level[1]) if level else 0.0
    kernels = [v for (rule, _), v in priority.items() if rule == "compile_kernels"]
    studies = {w: v for (rule, w), v in priority.items() if rule == "run_study"}
    assert len(kernels) == len(_drivers(tiny)) and len(studies) == len(TINY_JOBS)
    assert min(kernels) > max(studies.values())
    estimate = {f"study={c.study}, case={c.case}": c.wall_time
                for c in cost.estimate(cfg.load_config(tiny)).cases}
    for wildcards, value in studies.items():
        assert value == pytest.approx(1.0 + estimate.get(wildcards, 0.0)), wildcards
    figures = [v for (rule, _), v in priority.items()
               if rule in TINY_FIGURE_RULES - {"table3_comparison"}]
    tables = [priority[("reproduction_table", "")], priority[("table3_comparison", "")]]
    assert min(tables) > max(figures) and min(studies.values()) > max(tables)


def test_the_thread_count_reaches_the_study_jobs(tmp_path, package):
    def study_commands(*extra):
        proc = _snakemake(tmp_path, TINY, "-n", "-p", *extra, package=package)
        assert proc.returncode == 0, proc.stderr[-4000:]
        commands = [c for c in _shell_commands(proc.stdout) if "dualspin run" in c]
        assert len(commands) == len(TINY_JOBS)
        others = [c for c in _shell_commands(proc.stdout) if "dualspin run" not in c]
        assert others and not any("NUMBA_NUM_THREADS" in c for c in others)
        # Snakemake prints a job's thread count when it is above one: study jobs only.
        blocks = re.split(r"\n(?=(?:local)?rule \w+:)", proc.stdout)
        threaded = {b.split(":")[0].split()[-1] for b in blocks
                    if re.search(r"^\s+threads: \d+$", b, re.M)}
        return commands, threaded

    commands, threaded = study_commands()
    assert all(c.startswith("NUMBA_NUM_THREADS=1 dualspin run ") for c in commands), commands
    assert threaded == set()
    commands, threaded = study_commands("--set-threads", "run_study=2")
    assert all(c.startswith("NUMBA_NUM_THREADS=2 dualspin run ") for c in commands), commands
    assert threaded == {"run_study"}
    commands, _ = study_commands("--set-threads", "run_study=2", "--cores", "1")  # capped
    assert all(c.startswith("NUMBA_NUM_THREADS=1 dualspin run ") for c in commands), commands
    assert not (tmp_path / "results").exists()         # a dry run writes no slice


def test_minus_j_is_the_number_of_cores_in_all(tmp_path):
    """With the project's default profile, ``snakemake -j2`` never runs two 2-thread jobs
    at once (they would need four cores), while ``-j4`` does."""
    shutil.copytree(ROOT / "profiles", tmp_path / "profiles")
    (tmp_path / "Snakefile").write_text(
        'rule all:\n    input: "a", "b"\n\n'
        'rule job:\n    output: "{n}"\n    threads: 2\n'
        '    shell: "date +%s.%N > {output}.start; sleep 1.5; date +%s.%N > {output}"\n')
    exe = shutil.which("snakemake") or str(Path(sys.executable).with_name("snakemake"))

    def overlap(jobs: str) -> bool:
        for name in ("a", "b", "a.start", "b.start"):
            (tmp_path / name).unlink(missing_ok=True)
        proc = subprocess.run([exe, jobs], cwd=tmp_path, capture_output=True, text=True,
                              timeout=120)
        assert proc.returncode == 0, proc.stderr[-2000:]
        t = {n: float((tmp_path / n).read_text()) for n in ("a", "b", "a.start", "b.start")}
        return t["a.start"] < t["b"] and t["b.start"] < t["a"]

    assert not overlap("-j2")
    assert overlap("-j4")


def _files(path: Path) -> set[str]:
    return {str(p.relative_to(path)) for p in path.rglob("*")} if path.exists() else set()


def test_configfile_from_the_repository_root_runs_only_its_cases(package):
    before = _files(ROOT / "results")
    proc = _snakemake(None, "tests/data/tiny_config.yaml", "-n", "-F", package=package, cwd=ROOT)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-4000:]
    assert set(re.findall(r"wildcards: study=(\w+), case=([\w-]+)", out)) == TINY_JOBS
    assert set(re.findall(r"results/(\w+)/([\w-]+)\.nc", out)) == TINY_JOBS
    assert _files(ROOT / "results") == before
    ignored = subprocess.run(["git", "check-ignore", "-q", ".snakemake"], cwd=ROOT)
    assert ignored.returncode == 0


def test_several_configfiles_merge_in_the_order_given(tmp_path, package):
    def edit(config):
        config["studies"]["eigenvalues"]["cases"] = {
            "fp2_wz20": {"feature_point": "FP2", "wy2": 0, "wz2": 20}}
        config["studies"]["phase_trajectories"]["duration"]["value"] = 0.4

    other = _edited_config(TINY, tmp_path, edit)
    before = _files(ROOT / "results")

    def run_config(*files):
        proc = _snakemake(None, list(files), "-n", "-p", "-F", package=package, cwd=ROOT)
        assert proc.returncode == 0, proc.stderr[-4000:]
        report = next(c for c in _shell_commands(proc.stdout) if c.startswith("dualspin report"))
        args = shlex.split(report)
        config = json.loads(args[args.index("--config-json") + 1])
        jobs = set(re.findall(r"wildcards: study=(\w+), case=([\w-]+)", proc.stdout))
        return config, jobs

    # From the repository root: only these files, not config/config.yaml underneath.
    config, jobs = run_config("tests/data/tiny_config.yaml", other)
    assert jobs == TINY_JOBS | {("eigenvalues", "fp2_wz20")}
    assert config["studies"]["phase_trajectories"]["duration"]["value"] == 0.4
    config, jobs = run_config(other, "tests/data/tiny_config.yaml")
    assert jobs == TINY_JOBS | {("eigenvalues", "fp2_wz20")}
    assert config["studies"]["phase_trajectories"]["duration"]["value"] == 0.5
    assert _files(ROOT / "results") == before


def test_a_key_given_twice_in_a_configfile_stops_before_any_job(tmp_path):
    bad = tmp_path / "twice.yaml"
    bad.write_text(TINY.read_text() + "divergence_bound: {value: 45.0, unit: deg, "
                   "provenance: assumed, source: docs/protocols.md}\n")
    workdir = tmp_path / "work"
    workdir.mkdir()
    proc = _snakemake(workdir, bad)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert str(bad) in out and "'divergence_bound'" in out and "twice" in out, out[-4000:]
    assert not (workdir / "results").exists()


@pytest.mark.parametrize("path, value, message", [
    (("feature_points", "FP2", "density", "value"), -0.26,
     "feature_points.FP2.density.value' = -0.26: must be > 0"),
    (("rocket", "mass", "value"), 0.0, "rocket.mass.value' = 0.0: must be > 0"),
    (("studies", "eigenvalues", "cases", "fp2_wy40", "wy2"), float("inf"), "must be a finite number"),
    (("feature_points", "FP2", "spin", ), {"value": 1}, "unknown key(s) ['spin']"),
    (("rocket", "length", "value"), "long", "must be of type number"),
])
def test_invalid_config_stops_before_any_job(tmp_path, path, value, message):
    config = copy.deepcopy(yaml.safe_load(TINY.read_text()))
    node = config
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(config))
    workdir = tmp_path / "work"
    workdir.mkdir()
    proc = _snakemake(workdir, bad)
    assert proc.returncode != 0
    assert message in proc.stdout + proc.stderr
    assert not (workdir / "results").exists()


EXTRA_FIGURE = '''"""A figure added by one module: the eigenvalues of every eigenvalue case."""

from .style import COLUMN_WIDTH, new_figure, save, styled

__all__ = ["eigenvalue_cloud"]

FIGURE_DECLARATIONS = {
    "eigencloud": {
        "draws": "eigenvalue_cloud",
        "order": 20,
        "inputs": [{"study": "eigenvalues"}],
        "category": "4.1 Equilibria",
        "title": "Eigenvalues of every case",
        "shows": "The Jacobian eigenvalues of each eigenvalue case in the complex plane.",
        "paper": "Every equilibrium under wind is a stable focus.",
        "claims": r"Table 3",
        "caption": "Eigenvalues of the Jacobian at each case's equilibrium.",
    },
}


def eigenvalue_cloud(datasets, out_base):
    with styled():
        fig = new_figure(COLUMN_WIDTH, 2.5)
        ax = fig.add_subplot()
        for ds in datasets:
            ax.plot(ds["eig_real"].values, ds["eig_imag"].values, "o", label=ds.attrs["case"])
        ax.set_xlabel("Re λ [s⁻¹]")
        ax.set_ylabel("Im λ [rad s⁻¹]")
        save(fig, out_base)
'''


def test_a_new_figure_is_one_module_drawn_by_the_one_figure_rule(tiny_run, tiny, package,
                                                                  tmp_path):
    run = _copy_run(tiny_run, tmp_path)
    edited = Path(shutil.copytree(package, tmp_path / "package"))
    (edited / "dualspin" / "figures" / "eigencloud.py").write_text(EXTRA_FIGURE)
    proc = _snakemake(run, tiny, "--quiet", "rules", package=edited)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-4000:]
    # Its own job of the figure rule, and the report that now shows it; nothing else.
    assert _job_counts(out) == {"figure": 1, "html_report": 1, "all": 1}, out
    assert (run / "reports" / "figures" / "eigencloud.png").stat().st_size > 0
    assert (run / "reports" / "figures" / "eigencloud.svg").stat().st_size > 0
    assert "Eigenvalues of every case" in (run / "reports" / "report.html").read_text()
