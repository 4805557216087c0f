"""A summary of a case: its fibre sets, flow, time controls and written times."""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from foamfiber._case import (
    CLOUD_PROPERTIES,
    case_path,
    expand_path,
    merged_set,
    read_dictionary,
)
from foamfiber._results import read_state
from foamfiber._results import written_times as state_times
from foamfiber._run import has_mesh

__all__ = ["CaseInfo", "ContactStats", "SetInfo", "case_info"]


@dataclass(frozen=True)
class SetInfo:
    """One fibre set of a case (None where it cannot be told or nothing is written).

    Attributes
    ----------
    name : str
        Set name.
    n_segments, n_fibers_initial : int or None
        Segments per fibre; fibres the dictionary creates at the start
        (``count``, the ``points``, the fibres of the shape file; 0 for a set
        that is only injected).
    n_fibers_last, n_removed, n_escaped : int or None
        At the last written time: fibres, and the counters ``nRemoved``
        (walls) and ``nEscaped`` (open boundaries) of ``uniform/<cloud>State``.
    injection : str
        ``""`` without injection, else e.g. ``"patch inlet, rate 4000 /s from
        t = 0.05 s"`` (``injection`` of the set).
    n_injected : int or None
        With injection, fibres injected up to the last written time: those
        present, removed and escaped there less ``n_fibers_initial``.
    shape, placement : str
        ``straight``, ``zigzag`` or ``file``; ``box``, ``points`` or ``-``.
    forces : tuple of str
        Selected force terms.
    elastic : str
        ``E``, ``G`` and equilibrium of ``elasticJoints`` as text (or ``""``).
    start_end : str
        ``startEnd``: ``free``, ``pinned`` or ``clamped``.
    patch_counts : dict of str to dict of str to int, or None
        With ``patchInteraction``, at the last written time: per patch, the
        fibres that escaped, were removed, stuck or rebounded there.
    regime : str
        The last regime line of the set in the solver's log ``log.<application>``
        (largest segment Reynolds number, Stokes number, dt/tau, bending ratio;
        docs/model.md section 16), ``""`` without a log.
    regime_warning : str
        The solver's warning that the set's drag model was used outside its range
        (it names the term needed), ``""`` without one.
    contacts : ContactStats or None
        With contacts, the last row of the set in
        ``postProcessing/<cloud>/contacts/<start>/contacts.dat`` (docs/model.md 12.5).

    """

    name: str
    n_segments: int | None
    n_fibers_initial: int | None
    n_fibers_last: int | None
    shape: str
    placement: str
    forces: tuple[str, ...]
    elastic: str = ""
    start_end: str = "free"
    n_removed: int | None = None
    n_escaped: int | None = None
    patch_counts: dict[str, dict[str, int]] | None = None
    injection: str = ""
    n_injected: int | None = None
    regime: str = ""
    regime_warning: str = ""
    contacts: ContactStats | None = None


@dataclass(frozen=True)
class ContactStats:
    """Contacts of a set at one flow step (a row of ``contacts.dat``, model.md 12.5).

    Attributes
    ----------
    time : str
        The time [s], as written.
    n_fibers : int
        Fibres of the set.
    mean, variance : float
        Mean and variance over the fibres of the contacts per fibre with segments of
        other fibres [-].
    index : float
        Flocculation index ``variance/mean`` [-] (1 for a random placement: Poisson).

    """

    time: str
    n_fibers: int
    mean: float
    variance: float
    index: float


def _contact_stats(root: Path, cloud: str) -> dict[str, ContactStats]:
    """Return the last row of each set over the ``contacts.dat`` files of every start."""
    out: dict[str, tuple[float, ContactStats]] = {}
    for f in sorted((root / "postProcessing" / cloud / "contacts").glob("*/contacts.dat")):
        for line in f.read_text().splitlines():
            cols = line.split("\t")
            if line.startswith("#") or len(cols) < 6:
                continue
            try:
                t = float(cols[0])
                row = ContactStats(
                    cols[0], int(cols[2]), float(cols[3]), float(cols[4]), float(cols[5])
                )
            except ValueError:
                continue
            if cols[1] not in out or t >= out[cols[1]][0]:
                out[cols[1]] = (t, row)
    return {k: v[1] for k, v in out.items()}


@dataclass(frozen=True)
class CaseInfo:
    """Summary of a case (see :func:`case_info`).

    Attributes
    ----------
    case : Path
        Case folder.
    application : str
        ``application`` of the controlDict.
    start_time, end_time, delta_t : float or None
        Time controls [s].
    flow_type, flow : str or None, dict
        ``linear`` or ``interpolated`` (None without fibres); the ``flow`` dictionary.
    has_mesh : bool
        Whether ``constant/polyMesh`` exists.
    sets, written_times : tuple of SetInfo, tuple of str
        The fibre sets; the time folders holding a fibre state.

    """

    case: Path
    application: str
    start_time: float | None
    end_time: float | None
    delta_t: float | None
    flow_type: str | None
    flow: dict[str, Any]
    has_mesh: bool
    sets: tuple[SetInfo, ...]
    written_times: tuple[str, ...]

    def format(self) -> str:
        """Return the summary as text, as ``foamfiber info`` prints it."""

        def num(x: float | None) -> str:
            return "-" if x is None else f"{x:g}"

        lines = [
            f"case         {self.case}",
            f"application  {self.application or '-'}",
            f"time         {num(self.start_time)} .. {num(self.end_time)} s, "
            f"deltaT {num(self.delta_t)} s",
            f"mesh         {'yes' if self.has_mesh else 'no (run blockMesh)'}",
        ]
        if self.flow_type is None:
            lines.append("fibres       none (no constant/fiberCloudProperties)")
        else:
            extra = ""
            if self.flow_type == "linear":
                u0, g = self.flow.get("U0", [0, 0, 0]), self.flow.get("G")
                extra = f", U0 {_short(u0)}, G {_short(g)}"
            elif self.flow.get("frozen"):
                extra = ", frozen"
            lines.append(f"flow         {self.flow_type}{extra}")
            lines.append(f"fibre sets   {len(self.sets)}")
            last_time = self.written_times[-1] if self.written_times else None
            for s in self.sets:
                last = (
                    ""
                    if s.n_fibers_last is None
                    else f", {s.n_fibers_last} at the last write "
                    f"({_n(s.n_removed)} removed, {_n(s.n_escaped)} escaped)"
                )
                count = f"{_n(s.n_fibers_initial)} fibres x {_n(s.n_segments)} segments"
                if s.injection:
                    done = (
                        f"; {s.n_injected} by t = {last_time} s"
                        if s.n_injected is not None and last_time is not None
                        else ""
                    )
                    start = f"{count} at the start + " if s.n_fibers_initial else ""
                    count = (
                        f"{start}{_n(s.n_segments)}-segment fibres injected ({s.injection}{done})"
                    )
                lines.append(
                    f"  {s.name:<12} {count}, {s.shape}, placement {s.placement}{last}; "
                    f"forces {' '.join(s.forces) or '-'}"
                    + (f"; elastic joints {s.elastic}" if s.elastic else "")
                    + (f"; startEnd {s.start_end}" if s.start_end != "free" else "")
                )
                if s.patch_counts:
                    lines.append(f"  {'':<12} at the patches: {_patch_text(s.patch_counts)}")
                if s.regime:
                    lines.append(f"  {'':<12} regime (log): {s.regime}")
                if s.regime_warning:
                    lines.append(f"  {'':<12} warning: {s.regime_warning}")
                if s.contacts is not None:
                    c = s.contacts
                    lines.append(
                        f"  {'':<12} contacts at t = {c.time} s: {c.mean:g} per fibre "
                        f"(variance {c.variance:g}, flocculation index variance/mean "
                        f"{c.index:g}, {c.n_fibers} fibres)"
                    )
        times = self.written_times
        shown = " ".join(times) if len(times) <= 12 else " ".join([*times[:5], "...", *times[-5:]])
        lines.append(f"written      {len(times)} times with fibres: {shown or '-'}")
        return "\n".join(lines)


def _patch_text(counts: Mapping[str, Mapping[str, int]]) -> str:
    """``outlet escaped 12; walls stuck 2, rebound 40`` (non-zero counts only)."""
    parts = []
    for patch, c in counts.items():
        nonzero = [f"{k} {v}" for k, v in c.items() if v]
        if nonzero:
            parts.append(f"{patch} " + ", ".join(nonzero))
    return "; ".join(parts) or "none yet"


def _n(x: int | None) -> str:
    return "?" if x is None else str(x)


def _short(v: Any) -> str:
    try:
        return "(" + " ".join(f"{float(x):g}" for x in v) + ")"
    except TypeError:
        return str(v)


def _elastic_text(entries: Mapping[str, Any]) -> str:
    ej = entries.get("elasticJoints")
    if not isinstance(ej, Mapping):
        return "?"

    def num(x: Any) -> str:
        return f"{x:g}" if isinstance(x, (int, float)) and not isinstance(x, bool) else str(x)

    parts = [f"E {num(ej.get('E', '?'))}"]
    if "G" in ej:
        parts.append(f"G {num(ej['G'])}")
    eq = str(ej.get("equilibrium", "straight"))
    if eq == "curvature":
        eq += f" {_short(ej.get('curvature'))}"
    parts.append(f"equilibrium {eq}")
    if ej.get("dampingTime"):
        parts.append(f"dampingTime {num(ej['dampingTime'])}")
    return ", ".join(parts)


def _injection_text(entries: Mapping[str, Any]) -> str:
    """``injection`` of a set as text (``""`` without one)."""
    inj = entries.get("injection")
    if not isinstance(inj, Mapping) or str(inj.get("type", "none")) == "none":
        return ""

    def num(key: str, default: Any) -> str:
        x = inj.get(key, default)
        return f"{x:g}" if isinstance(x, (int, float)) and not isinstance(x, bool) else str(x)

    end = f" to {num('end', '')} s" if "end" in inj else ""
    return (
        f"{inj.get('type')} {inj.get('patch', '?')}, rate {num('rate', '?')} /s "
        f"from t = {num('start', 0)} s{end}"
    )


def _initial_count(entries: Mapping[str, Any], case: Path) -> int | None:
    if "placement" not in entries and _injection_text(entries):
        return 0  # injected only: no fibre at the start
    try:
        if entries.get("shape") == "file":
            n = int(entries["segments"])
            text = expand_path(str(entries["file"]), case).read_text()
            text = re.sub(r"//[^\n]*|^\s*#[^\n]*", " ", text, flags=re.MULTILINE)
            lines = [ln for ln in text.splitlines() if ln.split()]  # '//' and '#' comments
            return len(lines) // n
        pl = entries["placement"]
        if pl.get("type") == "box":
            return int(pl["count"])
        return len(pl["points"])
    except (KeyError, TypeError, ValueError, OSError):
        return None


_REGIME = re.compile(r"^\S+: regime of set (\S+): (.*)$")
_REGIME_WARNING = re.compile(r"Fibre set (\S+): (segment Reynolds number .*)$")


def _log_regimes(log: Path) -> tuple[dict[str, str], dict[str, str]]:
    """Return per set the last regime line and the regime warning of a solver log.

    Parameters
    ----------
    log : Path
        ``log.<application>`` of the case (absent: nothing).

    Returns
    -------
    regimes, warnings : dict of str to str
        Set name to the text after ``regime of set <name>:``; set name to the
        warning's text (``segment Reynolds number ...``).

    """
    regimes: dict[str, str] = {}
    warnings: dict[str, str] = {}
    if not log.is_file():
        return regimes, warnings
    for line in log.read_text(errors="replace").splitlines():
        m = _REGIME.match(line.strip())
        if m:
            regimes[m.group(1)] = m.group(2)
            continue
        w = _REGIME_WARNING.search(line.strip())
        if w:
            warnings[w.group(1)] = w.group(2)
    return regimes, warnings


def case_info(case: str | os.PathLike[str], *, cloud: str = "fiberCloud") -> CaseInfo:
    """Summarise a case: fibre sets, counts, written times, flow type.

    Parameters
    ----------
    case
        Case folder.
    cloud
        Cloud name.

    Returns
    -------
    CaseInfo
        The summary (``CaseInfo.format()`` gives the text of ``foamfiber info``).

    Raises
    ------
    CaseNotFoundError
        If the folder is not a case.

    """
    root = case_path(case)
    control = read_dictionary(root / "system" / "controlDict")

    def num(key: str) -> float | None:
        v = control.get(key)
        return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None

    times = tuple(state_times(root, cloud))
    last = read_state(root, times[-1], cloud) if times else {}
    props_path = root / CLOUD_PROPERTIES
    props = read_dictionary(props_path) if props_path.is_file() else None
    regimes, warnings = _log_regimes(root / f"log.{control.get('application', '')}")
    sets: list[SetInfo] = []
    stats = _contact_stats(root, cloud)
    flow: dict[str, Any] = {}
    flow_type = None
    if props is not None:
        flow = dict(props.get("flow") or {})
        flow_type = str(flow.get("type", "?"))
        for name, body in (props.get("fiberSets") or {}).items():
            if not isinstance(body, Mapping):
                continue
            entries, _ = merged_set(props, name)
            seg = entries.get("segments")
            forces = entries.get("forces", [])
            forces = [forces] if isinstance(forces, str) else list(forces)
            pl = entries.get("placement")
            w = last.get(name)
            injection = _injection_text(entries)
            initial = _initial_count(entries, root)
            injected = None
            if injection and w is not None and initial is not None:
                injected = w.n_fibers + w.n_removed + w.n_escaped - initial
            sets.append(
                SetInfo(
                    name=name,
                    n_segments=int(seg) if isinstance(seg, int) else None,
                    n_fibers_initial=initial,
                    injection=injection,
                    n_injected=injected,
                    n_fibers_last=None if w is None else w.n_fibers,
                    n_removed=None if w is None else w.n_removed,
                    n_escaped=None if w is None else w.n_escaped,
                    patch_counts=None if w is None else w.patch_counts,
                    shape=str(entries.get("shape", "?")),
                    placement=str(pl.get("type", "?")) if isinstance(pl, Mapping) else "-",
                    forces=tuple(str(f) for f in forces),
                    elastic=_elastic_text(entries) if "elasticJoints" in forces else "",
                    start_end=str(entries.get("startEnd", "free")),
                    regime=regimes.get(name, ""),
                    regime_warning=warnings.get(name, ""),
                    contacts=stats.get(name),
                )
            )
    return CaseInfo(
        case=root,
        application=str(control.get("application", "")),
        start_time=num("startTime"),
        end_time=num("endTime"),
        delta_t=num("deltaT"),
        flow_type=flow_type,
        flow=flow,
        has_mesh=has_mesh(root),
        sets=tuple(sets),
        written_times=times,
    )
