"""Which stored runs count: the one rule, used by every verb that reuses or reports a run.

A stored run (``results/<case>/<run-id>/run.nc``) counts for a resolved case when
:func:`counts` says so, from three things only:

    spec      its stored spec, read back with the current spec models, has the
              case's spec hash (:func:`stored_spec_hash`): a field added to the
              models later with a default that leaves behaviour as it was does not
              orphan older runs; a run made with ``--set`` matches only its own spec
    status    ``complete`` (and, for a report, ``unstable``: an unstable run keeps
              its frames up to the trouble and is reported as such)
    engine    its ``engine_version`` is ``stack.GENERATOR_VERSION``

Policies, by verb:

    reuse (``sphbench run``, ``sweep``, ``stability``: :func:`reusable`)
              complete, same spec, current engine. A run of an older engine is never
              reused: the case is run again.
    report    (:func:`reported`, :func:`catalogue_runs`, :func:`specified_runs`)
              complete or unstable, same spec, any engine; of the runs of one spec,
              a run of the current engine beats one of an older engine, and the
              newest wins between runs of the same class. A run of an older engine
              is reported only with a warning line (:func:`warn_engine`) that says
              so and asks for a rerun; never silently.

A catalogue variant with no run of its own spec is stood in for by its latest
complete non-sweep run (an experiment made with ``--set``), with a warning line
(:func:`catalogue_runs`, :func:`specified_runs`).

A stored run that cannot be read (a truncated or corrupt ``run.nc``) is skipped
by every selection, with one warning line naming it (:func:`attrs_of`).
"""
from __future__ import annotations

import functools
import sys
from dataclasses import dataclass
from pathlib import Path

from . import store
from .catalogue import spec_hash
from .spec import Case

REUSE_STATUSES = ("complete",)
REPORT_STATUSES = ("complete", "unstable")

_warned: set = set()


def _warn_once(key, msg: str) -> None:
    if key not in _warned:
        _warned.add(key)
        print(f"warning: {msg}", file=sys.stderr)


def run_id(case: Case) -> str:
    """The run folder name of a case: ``<variant or base>-<spec hash[:10]>``."""
    return f"{case.variant or 'base'}-{spec_hash(case)[:10]}"


def case_of(ds) -> Case:
    """The resolved case a stored run was made with (its spec attribute, validated)."""
    import tomllib

    from .catalogue import resolve_raw

    return resolve_raw(tomllib.loads(ds.attrs["spec"]), "run.nc", stored=True)


def engine_version() -> str:
    from .stack import GENERATOR_VERSION

    return GENERATOR_VERSION


def is_current(attrs: dict) -> bool:
    """The run was made by the current engine (generator version)."""
    return str(attrs.get("engine_version")) == engine_version()


def stored_spec_hash(path: Path) -> str | None:
    """The spec hash of a stored run's spec, read back with the current spec models
    (None when they reject it or the run cannot be read)."""
    a = attrs_of(path)
    if a is None or "spec" not in a:
        return None
    try:
        return _rehash(a["spec"])
    except Exception:  # noqa: BLE001 - a spec the current models reject matches nothing
        return None


@functools.lru_cache(maxsize=4096)
def _rehash(spec_text: str) -> str:
    import tomllib

    from .catalogue import resolve_raw

    return spec_hash(resolve_raw(tomllib.loads(spec_text), "run.nc", stored=True))


def attrs_of(path: Path) -> dict | None:
    """The attributes of a stored run, or None (with one warning line naming it)
    when the file cannot be read."""
    try:
        why = store.readable(path)  # a truncated or corrupt file, found before its attributes are trusted
        if why is not None:
            if not Path(path).exists():
                return None
            _warn_once(("attrs", str(path)), f"{why}; skipped")
            return None
        return store.run_attrs(path)
    except FileNotFoundError:
        return None
    except Exception as e:  # noqa: BLE001 - a corrupt or truncated file counts for nothing
        _warn_once(("attrs", str(path)), f"{path}: cannot be read ({type(e).__name__}); skipped")
        return None


def load(path: Path):
    """The dataset of a stored run, or None (with one warning line naming it) when it
    cannot be read."""
    try:
        return store.read(path)
    except Exception as e:  # noqa: BLE001 - a corrupt or truncated file counts for nothing
        _warn_once(("read", str(path)), f"{path}: cannot be read ({type(e).__name__}); skipped")
        return None


def counts(attrs: dict | None, stored_hash: str | None, want: set[str], statuses=REUSE_STATUSES,
           any_engine: bool = False) -> bool:
    """The rule: a stored run (its attributes and its stored spec's hash) counts for
    the specs ``want`` when it has one of them, one of ``statuses``, and (unless
    ``any_engine``) was made by the current engine."""
    if attrs is None or stored_hash not in want:
        return False
    if attrs.get("status") not in statuses:
        return False
    return any_engine or is_current(attrs)


@dataclass(frozen=True)
class Stored:
    """One stored run that counts: its file, attributes and stored spec hash."""

    path: Path
    attrs: dict
    spec_hash: str

    @property
    def current(self) -> bool:
        return is_current(self.attrs)


def _scan(name: str):
    """(path, attrs) of every readable stored run of a case, oldest first."""
    try:
        paths = store.runs(name, status=None)
    except FileNotFoundError:  # a run removed while scanning
        paths = [p for p in (store.results_root() / name).glob("*/run.nc") if p.exists()]
    for p in paths:
        a = attrs_of(p)
        if a is not None:
            yield p, a


def matching(cases, statuses=REPORT_STATUSES, any_engine: bool = True) -> dict[str, Stored]:
    """spec hash -> the stored run that counts for it (:func:`counts`), for these
    resolved cases: a current-engine run before an older one, then the newest. The
    keys are in the order their first run was made."""
    want = {spec_hash(c) for c in cases}
    out: dict[str, Stored] = {}
    for name in sorted({c.name for c in cases}):
        for p, a in _scan(name):  # oldest first: a newer run replaces an older
            if a.get("status") not in statuses:
                continue
            h = stored_spec_hash(p)
            if not counts(a, h, want, statuses, any_engine):
                continue
            s = Stored(p, a, h)
            old = out.get(h)
            if old is None or s.current or not old.current:
                out[h] = s
    return out


def reusable(case: Case) -> Path | None:
    """The stored run a verb may take instead of running ``case``: complete, of this
    spec, made by the current engine; the run folder of its id first, else the newest."""
    want = {spec_hash(case)}
    p = store.run_dir(case.name, run_id(case)) / "run.nc"
    if p.exists() and counts(attrs_of(p), stored_spec_hash(p), want):
        return p
    s = matching([case], statuses=REUSE_STATUSES, any_engine=False).get(spec_hash(case))
    return None if s is None else s.path


def reported(cases, statuses=REPORT_STATUSES) -> dict:
    """spec hash -> dataset of the run each of these cases is reported from (the
    report policy: any engine, see :func:`warn_engine`); unreadable runs skipped."""
    out = {}
    for h, s in matching(cases, statuses, any_engine=True).items():
        ds = load(s.path)
        if ds is not None:
            out[h] = ds
    return out


def warn_engine(name: str, runs: dict) -> None:
    """One warning line (stderr) for each run (label -> dataset) made by an older engine."""
    now = engine_version()
    for key, ds in runs.items():
        if str(ds.attrs.get("engine_version")) != now:
            print(f"warning: {name}/{key}: this run was made by an older engine (version "
                  f"{ds.attrs.get('engine_version', '1')}, now {now}); rerun it", file=sys.stderr)


def _stand_in(name: str, variant, key: str):
    """The latest complete non-sweep run of a variant, failing that its latest unstable
    one (its frames up to the last good one, as a catalogue run's are reported), with a
    warning that it is not the catalogue's setting (None when there is none)."""
    found = list(_scan(name))[::-1]  # latest first
    for status in REPORT_STATUSES:
        for p, a in found:
            if a.get("status") != status or (a.get("variant", "") or None) != variant:
                continue
            ds = load(p)
            if ds is not None and not ds.attrs.get("sweep"):
                print(f"warning: {name}/{key}: no run of the catalogue's spec; reporting {p.parent.name}, "
                      f"run with other settings{'' if status == 'complete' else ', ' + status} (`sphbench run {name}"
                      f"{'' if variant is None else ' --variant ' + variant}` makes the catalogue's)",
                      file=sys.stderr)
                return ds
    return None


def specified_runs(name: str, points=()) -> list:
    """Runs of the case's catalogue variants and of further specs of it (``points``: the
    points of its sweeps), each exactly as specified now (:func:`reported`): a list of
    datasets, oldest first. Experiments run with ``--set`` are left out, except that
    a catalogue variant with no run of its own (and no point of it) is stood in for
    by its latest non-sweep run, with a warning."""
    from .catalogue import load_all

    variants = list(load_all(name))
    runs = reported(variants + list(points))
    have = {ds.attrs.get("variant") or None for ds in runs.values()}
    out = list(runs.values())
    for case in variants:
        if case.variant not in have:
            ds = _stand_in(case.name, case.variant, case.variant or "base")
            if ds is not None:
                out.append(ds)
    warn_engine(name, {f"{ds.attrs.get('variant') or 'base'} ({ds.attrs.get('spec_hash', '')[:10]})": ds
                       for ds in out})
    return out


def catalogue_runs(name: str) -> dict:
    """The stored run of each catalogue variant of a case: variant name -> dataset.

    The run of the variant exactly as the catalogue specifies it now (:func:`reported`)
    comes first; failing that, the latest complete run of that variant made by
    `sphbench run` (with --set, say), never a sweep point, with a warning that it is
    not the catalogue's setting. Variants never run are absent."""
    from .catalogue import load_all

    out = {}
    cases = list(load_all(name))
    cur = reported(cases)
    for case in cases:
        key = case.variant or "base"
        h = spec_hash(case)
        if h in cur:
            out[key] = cur[h]
            continue
        ds = _stand_in(case.name, case.variant, key)
        if ds is not None:
            out[key] = ds
    warn_engine(name, out)
    return out


def has_runs(names) -> bool:
    """Some readable stored run of any of these cases, complete or unstable, exists."""
    return any(a.get("status") in REPORT_STATUSES for n in names for _, a in _scan(n))
