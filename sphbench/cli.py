"""sphbench command line: thin typer commands, no physics here."""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import List, Optional

import typer

from . import __version__
from .catalogue import SpecError, case_paths, find_case, load_all, parse_set, read_toml, spec_toml, variants_of

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Run, check and report SPH simulations of solids (cases of the thesis's Appendix A).")


def _lines(msg) -> list[str]:
    """The lines of an error message: split at newlines only, and any other character that
    is not printable (a control character in a spec's key, say) written as its escape, so
    that one problem stays on one line."""
    return ["".join(ch if ch.isprintable() or ch == "\t" else repr(ch)[1:-1] for ch in line)
            for line in str(msg).rstrip("\n").split("\n")]


def fail(msg: str, code: int = 2):
    for line in _lines(msg) if str(msg) else [""]:
        typer.echo(f"error: {line}", err=True)
    raise typer.Exit(code)


def _cases(case: str, variant, set_, spec, allow_large: bool | None = False):
    """The resolved cases; each checked against the machine's memory unless allow_large
    (None: not checked, for commands that allocate nothing)."""
    from .sizes import check

    name = str(spec) if spec else case
    try:
        overrides = parse_set(set_ or [])
        cases = load_all(name, variant, overrides)
        if allow_large is not None:
            for c in cases:
                check(c, _source(name), allow_large)
        return cases
    except (SpecError, ValueError) as e:
        fail(str(e))


def _source(name) -> str:
    """How error lines name a case's file (catalogue.source_name)."""
    from .catalogue import source_name

    return source_name(find_case(str(name)), str(name))


def _count(option: str, value, lo: int = 1, hi: int | None = None):
    """A CLI count within [lo, hi], or a one-line error naming the option."""
    if value is not None and hi is None and value < lo:
        fail(f"{option}: must be >= {lo} (got {value})")
    if value is not None and hi is not None and not lo <= value <= hi:
        fail(f"{option}: must be between {lo} and {hi} (got {value})")
    return value


def _threads(value):
    """--threads within 1 .. the cores numba was started with."""
    import numba

    return _count("--threads", value, 1, numba.config.NUMBA_NUM_THREADS)


ALLOW_LARGE = typer.Option(False, "--allow-large", help="run a case above the memory this machine has "
                           "available or with more than sizes.MAX_STEPS steps (see `sphbench show`)")


def version_callback(value: bool):
    if value:
        typer.echo(f"sphbench {__version__}")
        raise typer.Exit()


@app.callback()
def main(version: bool = typer.Option(False, "--version", callback=version_callback, is_eager=True,
                                      help="Print the version and exit."),
         catalogue: Optional[List[Path]] = typer.Option(
             None, "--catalogue", help="a folder of your own cases (*.toml, sweeps/*.toml), searched before the "
             "built-in catalogue; repeatable; the same as $SPHBENCH_CATALOGUE (folders separated by "
             "':'). `sphbench init DIR` makes one from the built-in catalogue")):
    import os

    from .catalogue import ENV_CATALOGUE, check_user_catalogues

    try:
        check_user_catalogues()
    except SpecError as e:
        fail(str(e))
    for d in catalogue or []:
        if not d.is_dir():
            fail(f"--catalogue: {d} is not a folder")
    if catalogue:  # through the environment, so that sweep worker processes see it too
        old = [d for d in os.environ.get(ENV_CATALOGUE, "").split(os.pathsep) if d]
        os.environ[ENV_CATALOGUE] = os.pathsep.join([str(d.resolve()) for d in catalogue] + old)


@app.command("list")
def list_cases():
    """List the catalogue's cases with a one-line description each."""
    for name, path in case_paths().items():
        raw = read_toml(path)
        var = [v for v in variants_of(raw) if v]
        extra = f"  [variants: {', '.join(var)}]" if var else ""
        typer.echo(f"{name:20s} {raw.get('description', '')}{extra}")


@app.command()
def show(case: str = typer.Argument(..., help="case name or path to a TOML file"),
         variant: Optional[str] = typer.Option(None, "--variant", help="show one variant"),
         set_: Optional[List[str]] = typer.Option(None, "--set", help="override key=value (dotted keys)"),
         code: bool = typer.Option(False, "--code", help="print the generated step's source instead (each "
                                   "term's block under a comment naming it)")):
    """Print the resolved spec (defaults filled in, variant and overrides applied) as TOML,
    after a comment line with its particle, step and memory estimate (sphbench/sizes.py);
    with --code, the source of the generated step the case runs (sphbench/stack.py)."""
    from .sizes import estimate

    for c in _cases(case, variant, set_, None, allow_large=None):
        typer.echo(f"# variant: {c.variant or 'base'}")
        if code:
            from .scene import build_scene

            typer.echo(build_scene(c).stack.source())
            continue
        try:
            typer.echo(f"# estimate: {estimate(c).line()}")
        except SpecError as e:
            typer.echo(f"# estimate: {e}")
        typer.echo(spec_toml(c))


@app.command()
def validate(paths: Optional[List[str]] = typer.Argument(None, help="TOML files, case names or sweep names "
                                                        "(default: the whole catalogue, sweeps included)"),
             allow_large: bool = ALLOW_LARGE):
    """Validate case specs (and build their particles) and sweeps (every point); one line per
    problem, each naming its file; non-zero exit if any is bad."""
    from .catalogue import source_name
    from .sizes import check
    from .sweep import expand, sweep_paths

    sweeps = sweep_paths()
    known = case_paths()
    items = paths or [str(p) for p in known.values()]
    sweep_items = [n for n in (paths or sweeps) if n in sweeps and (not paths or n not in known)]
    items = [i for i in items if i not in sweep_items]
    bad = 0
    for item in items:
        source = item
        try:
            source = source_name(find_case(item), item)
            cases = load_all(item)
            from .scene import build_scene

            counts = []
            for c in cases:
                check(c, source, allow_large)
                try:
                    sc = build_scene(c)
                except ValueError as e:  # a scene-level problem: name the file (and the variant)
                    raise SpecError(f"{source}: {f'variants.{c.variant}: ' if c.variant else ''}{e}") from None
                counts.append(sc.n)
            typer.echo(f"ok    {item}: {len(cases)} variant(s), {', '.join(map(str, counts))} particles")
        except (SpecError, ValueError) as e:
            bad += 1
            for line in _lines(e):
                typer.echo(f"error {line if line.startswith(source + ':') else source + ': ' + line}", err=True)
    for name in sweep_items:  # every point resolved, size-checked and built (sweep.expand)
        try:
            _, pts = expand(name, None, allow_large)
            typer.echo(f"ok    sweep {name}: {len(pts)} points")
        except (SpecError, ValueError) as e:
            bad += 1
            for line in _lines(e):
                typer.echo(f"error {sweeps[name].name}: {line}", err=True)
    if bad:
        raise typer.Exit(1)


@app.command()
def run(case: Optional[str] = typer.Argument(None, help="case name (see `sphbench list`); not needed with --spec"),
        variant: Optional[str] = typer.Option(None, "--variant", help="run only this variant"),
        set_: Optional[List[str]] = typer.Option(None, "--set", help="override key=value, e.g. time.t_end=100"),
        spec: Optional[Path] = typer.Option(None, "--spec", help="run this TOML file instead of a catalogue case"),
        force: bool = typer.Option(False, "--force", help="run again even if a complete run with this spec exists"),
        threads: Optional[int] = typer.Option(None, "--threads", help="numba threads (default: the idle cores)"),
        quiet: bool = typer.Option(False, "--quiet", help="no progress bar"),
        allow_large: bool = ALLOW_LARGE,
        resume: bool = typer.Option(False, "--resume", help="continue an interrupted run (Ctrl-C, SIGTERM or a "
                                    "kill after a checkpoint) from its last checkpoint; the result equals an "
                                    "uninterrupted run bit for bit")):
    """Run every variant of a case (or one); each is stored as results/<case>/<run-id>/run.nc.
    Exit 0 when every variant ends as it should: complete, or unstable for a variant that
    demonstrates a failure (expect = "unstable"); 1 otherwise."""
    from .runner import set_threads
    from .store import StoreError

    _threads(threads)
    if case is None and spec is None:
        fail("case: give a case name (see `sphbench list`) or --spec FILE")
    cases = _cases(case, variant, set_, spec, allow_large)
    set_threads(threads)
    from .scene import build_scene

    rc = 0
    for c in cases:
        label = c.name + (f"/{c.variant}" if c.variant else "")
        try:
            n = build_scene(c).n
        except ValueError as e:
            fail(f"{_source(spec or case)}: {f'variants.{c.variant}: ' if c.variant else ''}{e}")
        typer.echo(f"{label}: {n} particles", err=True)
        try:
            out = _run_with_progress(c, label, force, quiet, resume)
        except StoreError as e:
            fail(str(e))
        if out.reused:
            typer.echo(f"{label}: complete run with the same spec exists: {out.path} (use --force to rerun)")
            if c.expect == "unstable":
                typer.echo(f"{label}: expected to go unstable, but its run is complete", err=True)
                rc = 1
            continue
        res = out.result
        typer.echo(f"{label}: {res.status}, {res.particles} particles, {res.steps} steps, "
                   f"{res.wall_seconds:.2f} s wall (+{res.compile_seconds:.1f} s compile), "
                   f"{res.particle_steps_per_second:.3g} particle-steps/s -> {res.path}")
        if res.message:
            typer.echo(f"{label}: {res.message}", err=True)
        if res.status == "interrupted":  # stopped by a signal: the remaining variants are not run
            raise typer.Exit(1)
        want = c.expect or "complete"
        if res.status != want:
            rc = 1
            if want != "complete":
                typer.echo(f"{label}: expected to end {want}, but it ended {res.status}", err=True)
        elif want != "complete":
            typer.echo(f"{label}: {res.status} as expected (this variant demonstrates the failure)", err=True)
    raise typer.Exit(rc)


def _run_with_progress(c, label, force, quiet, resume=False):
    from .runner import run_case

    if quiet or not sys.stderr.isatty():
        last = [time.time(), -1]

        def prog(frac):
            if time.time() - last[0] > 10 and int(frac * 10) != last[1]:
                last[0], last[1] = time.time(), int(frac * 10)
                print(f"{label}: {100 * frac:.0f}%", file=sys.stderr, flush=True)

        return run_case(c, force=force, progress=None if quiet else prog, resume=resume)
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    with Progress(TextColumn(label), BarColumn(), TextColumn("{task.percentage:>3.0f}%"), TimeElapsedColumn(),
                  TimeRemainingColumn(), transient=True) as bar:
        task = bar.add_task(label, total=1.0)
        return run_case(c, force=force, progress=lambda f: bar.update(task, completed=f), resume=resume)


@app.command()
def sweep(name: str = typer.Argument(..., help="sweep name (catalogue/sweeps/NAME.toml)"),
          jobs: Optional[int] = typer.Option(None, "--jobs", help="parallel processes (default: cores)"),
          set_: Optional[List[str]] = typer.Option(None, "--set", help="override applied to every point"),
          force: bool = typer.Option(False, "--force", help="rerun points that already have a complete run"),
          dry_run: bool = typer.Option(False, "--dry-run", help="validate and list the points, run nothing"),
          points: Optional[List[str]] = typer.Option(None, "--points", help="run only the points whose name "
                                                      "matches this glob (repeatable); all are still validated"),
          allow_large: bool = ALLOW_LARGE,
          scheduler: Optional[str] = typer.Option(None, "--scheduler", help="run the points on the Dask cluster "
                                                  "whose scheduler is at this address (tcp://HOST:PORT); results "
                                                  "come back and are stored here (needs the dask extra)"),
          dask: bool = typer.Option(False, "--dask", help="run the points on a local Dask cluster of --jobs "
                                    "single-thread worker processes (needs the dask extra)"),
          threads: Optional[int] = typer.Option(None, "--threads", help="numba threads per point (default: "
                                                "cores / jobs locally, 1 on Dask workers)"),
          resume: bool = typer.Option(False, "--resume", help="continue interrupted points from their "
                                      "checkpoints (local processes only)")):
    """Run a sweep: every point validated first, then run in parallel local processes, or on a
    Dask cluster (--scheduler, --dask) with the results stored here exactly as local runs are.
    SIGTERM or Ctrl-C stops it: finished points keep their runs, running ones are stored as
    interrupted; the same command runs the rest (--resume continues the interrupted ones).
    Exit 1 when any point failed or did not run (each with its reason), 0 when all ended as
    they should."""
    from .sweep import dask_executor, expand, run_sweep

    _count("--jobs", jobs)
    failed: list = []
    try:
        if dry_run:
            raw, pts = expand(name, set_, allow_large)
            if points:
                from fnmatch import fnmatchcase

                pts = [p for p in pts if any(fnmatchcase(p.name, pat) for pat in points)]
            for p in pts:
                typer.echo(f"{p.name}: {p.case.name}/{p.case.variant or 'base'} {p.params}")
            return
        if scheduler or dask:
            if scheduler and dask:
                fail("--scheduler and --dask: give one (--dask starts a local cluster)")
            if resume:
                fail("--resume: only for a sweep on local processes (a Dask point's checkpoint stays on its worker)")
            _count("--threads", threads)
            with dask_executor(scheduler, jobs) as ex:
                path = run_sweep(name, jobs=jobs, force=force, extra_set=set_, echo=typer.echo, only=points,
                                 failed=failed, allow_large=allow_large, executor=ex, ship=True, threads=threads or 1)
        else:
            _count("--threads", threads)
            path = run_sweep(name, jobs=jobs, force=force, extra_set=set_, echo=typer.echo, only=points, failed=failed,
                             allow_large=allow_large, threads=threads, resume=resume)
    except (SpecError, ValueError) as e:
        fail(str(e))
    except (ImportError, OSError, TimeoutError) as e:  # no dask extra, or no scheduler at that address
        fail(f"--scheduler: {e}" if scheduler else str(e))
    typer.echo(f"sweep {name}: summary -> {path}")
    if failed:
        fail("\n".join([f"sweep {name}: {len(failed)} point(s) failed"]
                       + [f"sweep {name}, point {n}: {st}: {msg or 'no message'}" for n, st, msg in failed]), 1)


@app.command()
def report(cases: Optional[List[str]] = typer.Argument(None, help="reports to write, or cases (a case file "
                                                       "FILE.toml too; default: every report with runs to read)"),
           out: Path = typer.Option(Path("reports"), "--out", help="folder for the PDFs and JSON")):
    """Write reports/<name>.pdf and reports/<name>.json from the runs of the catalogue's
    specs (and of the case's sweeps); a run made with --set stands in, with a warning, only
    for a variant that has no run of its own. A case that no report reads (one of your own,
    a case file) gets its overview: energy, momentum, the conditions' forces, the particles."""
    from .report import report_case, with_data

    names = cases or with_data()
    if not names:
        fail("no runs to report: run a case first (sphbench run plate_hole)")
    for name in names:
        try:
            pdf, js = report_case(name, out)
        except FileNotFoundError as e:
            if cases:
                fail(f"report {name}: {e}")
            typer.echo(f"{name}: skipped: {e}", err=True)  # some runs, not those this report reads
            continue
        except (SpecError, ValueError) as e:
            fail(f"report {name}: {e}")
        typer.echo(f"{name}: {pdf} {js}")


@app.command()
def bench(case: str = typer.Argument("plate_hole"),
          variant: Optional[str] = typer.Option(None, "--variant",
                                                help="the variant to time (default: the case's first)"),
          steps: int = typer.Option(200, "--steps", help="steps per timed repeat"),
          repeats: int = typer.Option(5, "--repeats", help="timed repeats (median reported)"),
          threads: Optional[int] = typer.Option(None, "--threads"),
          set_: Optional[List[str]] = typer.Option(None, "--set", help="override key=value"),
          as_json: bool = typer.Option(False, "--json", help="print the measurements as JSON"),
          allow_large: bool = ALLOW_LARGE):
    """Time a case after compilation: particle-steps/s, pairs/s, compile time, phase split."""
    from .bench import bench_case
    from .runner import set_threads

    _count("--steps", steps)
    _count("--repeats", repeats)
    _threads(threads)
    set_threads(threads)
    c = _cases(case, variant, set_, None, allow_large)[0]
    res = bench_case(c, steps=steps, repeats=repeats)
    from . import store
    from .bench import save

    path = save(res, store.results_root())
    if as_json:
        typer.echo(json.dumps(res, indent=2))
        return
    typer.echo(f"{c.name}: {res['particles']} particles, {res['pairs']} pairs, {res['threads']} threads, "
               f"median of {repeats} x {steps} steps")
    typer.echo(f"  particle-steps/s  {res['particle_steps_per_second']:.4g}")
    typer.echo(f"  pairs/s           {res['pairs_per_second']:.4g}")
    typer.echo(f"  compile           {res['compile_seconds']:.2f} s")
    typer.echo(f"  peak memory       {res['peak_memory_bytes'] / 2**20:.0f} MiB")
    typer.echo(f"  time per step     {1e3 * res['seconds_per_step']:.3f} ms, of which (each phase timed alone):")
    for k, v in res["phase_seconds_per_step"].items():
        typer.echo(f"    {k:24s} {1e3 * v:.3f} ms")
    typer.echo(f"  phases / total    {res['phase_sum_over_total']:.2f}")
    typer.echo(f"  saved to {path}")


@app.command()
def stability(cases: Optional[List[str]] = typer.Argument(None, help="suite cases to run (default: all)"),
              as_json: bool = typer.Option(False, "--json", help="print the table as a JSON list of objects"),
              force: bool = typer.Option(False, "--force", help="rerun cases that already have a complete run"),
              threads: Optional[int] = typer.Option(None, "--threads", help="numba threads (default: the idle cores)")):
    """Run the stability suite (hard cases) and print case, verdict, the measure behind it and
    the step at which trouble began. Verdicts come from measured quantities only (sphbench/stability.py)."""
    from .runner import set_threads
    from .stability import SUITE, format_table, run_suite

    known = [s.name for s in SUITE]
    for c in cases or []:
        if c not in known:
            fail(f"stability: unknown suite case {c!r} (known: {', '.join(known)})")
    _threads(threads)
    set_threads(threads)
    try:
        rows = run_suite(cases, force=force, echo=None if as_json else (lambda m: typer.echo(m, err=True)))
    except (SpecError, ValueError) as e:
        fail(str(e))
    if as_json:
        from .report.common import clean

        typer.echo(json.dumps(clean(rows), indent=2))
    else:
        typer.echo(format_table(rows))


@app.command()
def docs(reports: Path = typer.Option(Path("reports"), "--reports",
                                      help="folder of report JSON to snapshot into docs/data/"),
         check: bool = typer.Option(False, "--check", help="render from docs/data/ only and fail if "
                                    "docs/RESULTS.md differs; copy nothing"),
         strict: bool = typer.Option(False, "--strict", help="fail when a figure has no value in the JSON")):
    """Regenerate docs/RESULTS.md: copy the reports/*.json that docs/RESULTS.md.in names into
    docs/data/, then render the template from that snapshot."""
    from .results_doc import TemplateError, build, docs_dir, snapshot

    root = docs_dir()
    if not (root / "RESULTS.md.in").exists():
        fail(f"docs: no template {root / 'RESULTS.md.in'}")
    try:
        if not check:
            copied, absent = snapshot(reports, root)
            typer.echo(f"docs: snapshot {len(copied)} report(s) from {reports} into {root / 'data'}"
                       + (f"; no {', '.join(a + '.json' for a in absent)} there (kept the snapshot's)"
                          if absent else ""), err=True)
        out = build(root)
    except (TemplateError, ValueError) as e:
        fail(f"docs: {e}")
    absent_reports: dict = {}
    for m in out.missing:
        name = m.rsplit(": no report ", 1)[1] if ": no report " in m else None
        if name:
            absent_reports[name] = absent_reports.get(name, 0) + 1
        else:
            typer.echo(f"not measured: {m}", err=True)
    for name, n in absent_reports.items():
        typer.echo(f"not measured: {n} figure(s) of {name} (no docs/data/{name})", err=True)
    target = root / "RESULTS.md"
    if check:
        if not target.exists() or target.read_text() != out.text:
            fail(f"docs: {target} is not what {root / 'RESULTS.md.in'} and {root / 'data'} render "
                 f"(run `sphbench docs`)", 1)
        typer.echo(f"docs: {target} matches its template and snapshot")
    else:
        tmp = target.with_name(".RESULTS.md.tmp")
        tmp.write_text(out.text)
        tmp.replace(target)
        typer.echo(f"docs: {target} ({len(out.used)} reports, {len(out.missing)} figures not measured)")
    if strict and out.missing:
        raise typer.Exit(1)


@app.command()
def init(folder: Path = typer.Argument(..., help="folder to create (or an empty one) for your own copy"),
         force: bool = typer.Option(False, "--force", help="overwrite files of the same name already there")):
    """Copy the built-in catalogue (cases and sweeps/) into FOLDER to edit. Use it with
    `sphbench --catalogue FOLDER ...` or `export SPHBENCH_CATALOGUE=FOLDER`: its cases and sweeps
    are found by name before the built-in ones."""
    import shutil

    from .catalogue import CATALOGUE

    files = sorted(CATALOGUE.glob("*.toml")) + sorted(CATALOGUE.glob("sweeps/*.toml"))
    if folder.exists() and not folder.is_dir():
        fail(f"init: {folder} is a file, not a folder")
    clash = [f.relative_to(CATALOGUE) for f in files if (folder / f.relative_to(CATALOGUE)).exists()]
    if clash and not force:
        fail(f"init: {folder} already has {len(clash)} of the catalogue's files (e.g. {clash[0]}); "
             f"--force overwrites them")
    try:
        (folder / "sweeps").mkdir(parents=True, exist_ok=True)
        for f in files:
            shutil.copyfile(f, folder / f.relative_to(CATALOGUE))
    except OSError as e:
        fail(f"init: {folder}: {e.strerror or e}")
    n_sweeps = sum(1 for f in files if f.parent.name == "sweeps")
    typer.echo(f"{folder}: {len(files) - n_sweeps} cases and {n_sweeps} sweeps copied from {CATALOGUE}; "
               f"use them with: sphbench --catalogue {folder} list  (or export SPHBENCH_CATALOGUE={folder})")


@app.command()
def export(run: str = typer.Argument(..., help="a run.nc file, its run folder, or a case name (its newest "
                                     "complete run)"),
           variant: Optional[str] = typer.Option(None, "--variant", help="with a case name: that variant's newest run"),
           out: Optional[Path] = typer.Option(None, "--out", help="folder for the files (default: vtk/ beside run.nc)"),
           frames: Optional[str] = typer.Option(None, "--frames", help="frames to write: '0,10,-1' (negative from "
                                                "the end) or a start:stop:step slice such as '::5' (default: all)")):
    """Write a run for ParaView: one VTK .vtu file per frame (points with velocity, stress tensor, von Mises
    stress, pressure, density, mass, body and every stored per-particle field such as damage or plastic
    strain) and a .pvd time series that ParaView opens in one step."""
    from .api import find_run
    from .export import export_vtk

    try:
        pvd = export_vtk(find_run(run, variant), out, frames)
    except (FileNotFoundError, ValueError) as e:
        fail(str(e))
    from .export import read_pvd

    typer.echo(f"{pvd} ({len(read_pvd(pvd))} frame files)")


@app.command()
def animate(run: str = typer.Argument(..., help="a run.nc file, its run folder, or a case name (its newest "
                                      "complete run)"),
            field: str = typer.Option("von_mises", "--field", help="colour by: von_mises, pressure, density, speed, "
                                      "velocity_x, stress_xx, stress_xy, damage, plastic_strain, body, ... (a wrong "
                                      "name lists the run's fields)"),
            variant: Optional[str] = typer.Option(None, "--variant", help="with a case name: that variant's newest run"),
            out: Optional[Path] = typer.Option(None, "--out", help="output file, .mp4 or .gif (default: "
                                               "<field>.mp4 beside run.nc)"),
            fps: int = typer.Option(10, "--fps", min=1, help="frames per second"),
            frames: Optional[str] = typer.Option(None, "--frames", help="frames to show, as for export"),
            limits: Optional[tuple[float, float]] = typer.Option(None, "--limits", help="colour range LO HI "
                                                                  "(default: the field's range over the run)")):
    """Animate a run: the particle map coloured by one field with fixed colour limits, a colour bar and the
    time (3D: a plan view and a cut). MP4 through the ffmpeg that imageio-ffmpeg ships; GIF where that is
    missing or --out ends in .gif."""
    from .animate import animate_run
    from .api import find_run

    try:
        path = animate_run(find_run(run, variant), field, out, fps=fps, frames=frames, limits=limits)
    except (FileNotFoundError, ValueError) as e:
        fail(str(e))
    typer.echo(str(path))


if __name__ == "__main__":
    app()
