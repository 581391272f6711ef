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


def fail(msg: str, code: int = 2):
    typer.echo(f"error: {msg}", err=True)
    raise typer.Exit(code)


def _cases(case: str, variant, set_, spec):
    try:
        overrides = parse_set(set_ or [])
        return load_all(str(spec) if spec else case, variant, overrides)
    except (SpecError, ValueError) as e:
        fail(str(e))


def version_callback(value: bool):
    if value:
        typer.echo(f"sphbench {__version__}")
        raise typer.Exit()


@app.callback()
def main(version: bool = typer.Option(False, "--version", callback=version_callback, is_eager=True,
                                      help="Print the version and exit.")):
    pass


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
         set_: Optional[List[str]] = typer.Option(None, "--set", help="override key=value (dotted keys)")):
    """Print the resolved spec (defaults filled in, variant and overrides applied) as TOML."""
    for c in _cases(case, variant, set_, None):
        from .scene import build_scene

        typer.echo(f"# variant: {c.variant or 'base'}")
        typer.echo(spec_toml(c))


@app.command()
def validate(paths: Optional[List[str]] = typer.Argument(None, help="TOML files or case names (default: whole catalogue)")):
    """Validate case specs; one line per problem, non-zero exit if any is bad."""
    items = paths or [str(p) for p in case_paths().values()]
    bad = 0
    for item in items:
        try:
            cases = load_all(item)
            from .scene import build_scene

            counts = []
            for c in cases:
                sc = build_scene(c)
                counts.append(sc.n)
            typer.echo(f"ok    {item}: {len(cases)} variant(s), {', '.join(map(str, counts))} particles")
        except (SpecError, ValueError) as e:
            bad += 1
            for line in str(e).splitlines():
                typer.echo(f"error {line}", err=True)
    if bad:
        raise typer.Exit(1)


@app.command()
def run(case: str = typer.Argument(..., help="case name (see `sphbench list`)"),
        variant: Optional[str] = typer.Option(None, "--variant", help="run only this variant"),
        set_: Optional[List[str]] = typer.Option(None, "--set", help="override key=value, e.g. time.t_end=100"),
        spec: Optional[Path] = typer.Option(None, "--spec", help="run this TOML file instead of a catalogue case"),
        force: bool = typer.Option(False, "--force", help="run again even if a complete run with this spec exists"),
        threads: Optional[int] = typer.Option(None, "--threads", help="numba threads (default: all cores)"),
        quiet: bool = typer.Option(False, "--quiet", help="no progress bar")):
    """Run every variant of a case (or one); each is stored as results/<case>/<run-id>/run.nc."""
    from .runner import set_threads

    cases = _cases(case, variant, set_, spec)
    set_threads(threads)
    from .scene import build_scene

    rc = 0
    for c in cases:
        label = c.name + (f"/{c.variant}" if c.variant else "")
        try:
            n = build_scene(c).n
        except ValueError as e:
            fail(str(e))
        typer.echo(f"{label}: {n} particles", err=True)
        out = _run_with_progress(c, label, force, quiet)
        if out.reused:
            typer.echo(f"{label}: complete run with the same spec exists: {out.path} (use --force to rerun)")
            continue
        res = out.result
        typer.echo(f"{label}: {res.status}, {res.particles} particles, {res.steps} steps, "
                   f"{res.wall_seconds:.2f} s wall (+{res.compile_seconds:.1f} s compile), "
                   f"{res.particle_steps_per_second:.3g} particle-steps/s -> {res.path}")
        if res.message:
            typer.echo(f"{label}: {res.message}", err=True)
        if res.status != "complete":
            rc = 1
    raise typer.Exit(rc)


def _run_with_progress(c, label, force, quiet):
    from .runner import run_case

    if quiet or not sys.stderr.isatty():
        last = [time.time(), -1]

        def prog(frac):
            if time.time() - last[0] > 10 and int(frac * 10) != last[1]:
                last[0], last[1] = time.time(), int(frac * 10)
                print(f"{label}: {100 * frac:.0f}%", file=sys.stderr, flush=True)

        return run_case(c, force=force, progress=None if quiet else prog)
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    with Progress(TextColumn(label), BarColumn(), TextColumn("{task.percentage:>3.0f}%"), TimeElapsedColumn(),
                  TimeRemainingColumn(), transient=True) as bar:
        task = bar.add_task(label, total=1.0)
        return run_case(c, force=force, progress=lambda f: bar.update(task, completed=f))


@app.command()
def sweep(name: str = typer.Argument(..., help="sweep name (catalogue/sweeps/NAME.toml)"),
          jobs: Optional[int] = typer.Option(None, "--jobs", help="parallel processes (default: cores)"),
          set_: Optional[List[str]] = typer.Option(None, "--set", help="override applied to every point"),
          force: bool = typer.Option(False, "--force", help="rerun points that already have a complete run"),
          dry_run: bool = typer.Option(False, "--dry-run", help="validate and list the points, run nothing"),
          points: Optional[List[str]] = typer.Option(None, "--points", help="run only the points whose name "
                                                      "matches this glob (repeatable); all are still validated")):
    """Run a sweep: every point validated first, then run in parallel local processes."""
    from .sweep import expand, run_sweep

    try:
        if dry_run:
            raw, pts = expand(name, set_)
            if points:
                from fnmatch import fnmatchcase

                pts = [p for p in pts if any(fnmatchcase(p.name, pat) for pat in points)]
            for p in pts:
                typer.echo(f"{p.name}: {p.case.name}/{p.case.variant or 'base'} {p.params}")
            return
        path = run_sweep(name, jobs=jobs, force=force, extra_set=set_, echo=typer.echo, only=points)
    except (SpecError, ValueError) as e:
        fail(str(e))
    typer.echo(f"sweep {name}: summary -> {path}")


@app.command()
def report(cases: Optional[List[str]] = typer.Argument(None, help="cases to report (default: every case with runs)"),
           out: Path = typer.Option(Path("reports"), "--out", help="folder for the PDFs and JSON")):
    """Write reports/<case>.pdf and reports/<case>.json from the runs of the catalogue's
    specs (and of the case's sweeps); a run made with --set stands in, with a warning, only
    for a variant that has no run of its own."""
    from .report import REPORTS, report_case

    names = cases or [n for n in REPORTS if _has_runs(n)]
    if not names:
        fail("no runs to report: run a case first (sphbench run plate_hole)")
    for name in names:
        try:
            pdf, js = report_case(name, out)
        except (SpecError, ValueError, FileNotFoundError) as e:
            fail(f"report {name}: {e}")
        typer.echo(f"{name}: {pdf} {js}")


def _has_runs(name):
    from . import store

    return bool(store.runs(name))


@app.command()
def bench(case: str = typer.Argument("plate_hole"),
          variant: Optional[str] = typer.Option(None, "--variant",
                                                help="the variant to time (default: the case's first)"),
          steps: int = typer.Option(200, "--steps", help="steps per timed repeat"),
          repeats: int = typer.Option(5, "--repeats", help="timed repeats (median reported)"),
          threads: Optional[int] = typer.Option(None, "--threads"),
          set_: Optional[List[str]] = typer.Option(None, "--set", help="override key=value"),
          as_json: bool = typer.Option(False, "--json", help="print the measurements as JSON")):
    """Time a case after compilation: particle-steps/s, pairs/s, compile time, phase split."""
    from .bench import bench_case
    from .runner import set_threads

    set_threads(threads)
    c = _cases(case, variant, set_, None)[0]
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
              threads: Optional[int] = typer.Option(None, "--threads", help="numba threads (default: all cores)")):
    """Run the stability suite (hard cases, issue 4) and print case, verdict, the measure behind it and
    the step at which trouble began. Verdicts come from measured quantities only (sphbench/stability.py)."""
    from .runner import set_threads
    from .stability import SUITE, format_table, run_suite

    known = [s.name for s in SUITE]
    for c in cases or []:
        if c not in known:
            fail(f"stability: unknown suite case {c!r} (known: {', '.join(known)})")
    set_threads(threads)
    try:
        rows = run_suite(cases, force=force, echo=None if as_json else (lambda m: typer.echo(m, err=True)))
    except (SpecError, ValueError) as e:
        fail(str(e))
    if as_json:
        from .report import clean

        typer.echo(json.dumps(clean(rows), indent=2))
    else:
        typer.echo(format_table(rows))


if __name__ == "__main__":
    app()
