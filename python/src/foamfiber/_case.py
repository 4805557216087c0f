"""Case set-up: copy a tutorial, read and edit the case dictionaries in place.

Dictionaries are read and edited with foamlib, which changes only the entry
it is given and keeps the rest of the file (banner, comments, other entries)
as it was. PyFoam's ``ParsedParameterFile`` rewrites the whole file and cannot
parse ``wallInteraction remove;`` at all; ``benchmarks/dictionary_edit.py``
measures both.

Parameter keys
--------------
A key names one entry, its components separated by dots. The first
component is a file or a top-level keyword of ``constant/fiberCloudProperties``:

============================  ==========================================
key                           entry
============================  ==========================================
``flow.G``                    ``G`` in ``flow`` of fiberCloudProperties
``fiberSets.horizontal.d``    ``d`` of the fibre set ``horizontal``
``fiberDefaults.segments``    ``segments`` shared by every fibre set
``rhoFluid``, ``g``, ...      top-level entries of fiberCloudProperties
``controlDict.endTime``       ``endTime`` in ``system/controlDict``
``transportProperties.nu``    ``nu`` in ``constant/transportProperties``
``blockMeshDict.scale``       also ``fvSchemes.*``, ``fvSolution.*``,
                              ``fiberCloudProperties.*``
============================  ==========================================
"""

from __future__ import annotations

import difflib
import os
import re
import shutil
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "CaseNotFoundError",
    "case_path",
    "cloud_keywords",
    "expand_path",
    "get_parameter",
    "list_tutorials",
    "merged_set",
    "new_case",
    "parse_value",
    "read_dictionary",
    "resolve_key",
    "set_parameters",
    "tutorials_dir",
]

#: Files addressed by the first component of a parameter key
DICTIONARY_FILES: dict[str, str] = {
    "controlDict": "system/controlDict",
    "blockMeshDict": "system/blockMeshDict",
    "fvSchemes": "system/fvSchemes",
    "fvSolution": "system/fvSolution",
    "transportProperties": "constant/transportProperties",
    "fiberCloudProperties": "constant/fiberCloudProperties",
}

CLOUD_PROPERTIES = "constant/fiberCloudProperties"

_REPO_ROOT = Path(__file__).resolve().parents[3]


def cloud_keywords(case: str | os.PathLike[str] | None = None) -> list[str]:
    """Top-level keywords of ``constant/fiberCloudProperties``, from their one definition.

    They are the entries of ``etc/caseDicts/fiberCloudProperties`` (the
    solver's documented example with every keyword, ``$FOAMFIBER_DIR`` or the
    source tree this package runs from), and those of the case's own file.
    """
    names: list[str] = []
    for folder in (os.environ.get("FOAMFIBER_DIR"), _REPO_ROOT):
        doc = Path(folder or "") / "etc" / "caseDicts" / "fiberCloudProperties"
        if folder and doc.is_file():
            names += list(read_dictionary(doc))
            break
    own = Path(case or "") / CLOUD_PROPERTIES
    if case is not None and own.is_file():
        names += [k for k in read_dictionary(own) if k not in names]
    return names


class CaseNotFoundError(FileNotFoundError):
    """The folder is not an OpenFOAM case (no ``system/controlDict``)."""


def case_path(case: str | os.PathLike[str]) -> Path:
    """Return the absolute path of a case folder, checking that it is one.

    Parameters
    ----------
    case
        Case folder.

    Returns
    -------
    Path
        The resolved folder.

    Raises
    ------
    CaseNotFoundError
        If the folder does not exist or has no ``system/controlDict``.

    """
    path = Path(case).expanduser().resolve()
    if not path.is_dir():
        raise CaseNotFoundError(f"{path}: no such case folder")
    if not (path / "system" / "controlDict").is_file():
        raise CaseNotFoundError(f"{path}: not an OpenFOAM case (no system/controlDict)")
    return path


def tutorials_dir() -> Path:
    """Return the folder of the foamfiber tutorials.

    ``$FOAM_TUTORIALS`` when it holds foamfiber's tutorials (``etc/bashrc`` sets
    it), else ``tutorials/`` of the source tree this package is installed from.

    Returns
    -------
    Path
        The folder (it may not exist for a non-editable install).

    """
    env = os.environ.get("FOAM_TUTORIALS")
    if env and (Path(env) / "imposedShear").is_dir():
        return Path(env)
    return _REPO_ROOT / "tutorials"


def list_tutorials() -> list[str]:
    """Return the names of the tutorials that :func:`new_case` can copy, sorted."""
    root = tutorials_dir()
    if not root.is_dir():
        return []
    return sorted(p.name for p in root.iterdir() if (p / "system" / "controlDict").is_file())


def _is_time_name(name: str) -> bool:
    try:
        float(name)
    except ValueError:
        return False
    return True


def new_case(
    tutorial: str | os.PathLike[str],
    dest: str | os.PathLike[str],
    *,
    overwrite: bool = False,
) -> Path:
    """Create a case by copying a tutorial (or any case), ready to run.

    Run output is left behind (time folders, ``log.*``, ``VTK``, ``images``,
    ``postProcessing``, ``processor*``, the mesh ``constant/polyMesh``) and
    ``0`` is restored from ``0.orig`` when the source has one (foamlib's
    ``FoamCase.restore_0_dir``). The copy itself is not foamlib's
    ``FoamCase.clone``: with an ``Allclean`` (every tutorial has one) that
    copies the whole case with its run output and then runs the script, and
    without one it still copies ``VTK``, ``postProcessing`` and ``images``;
    this copy never copies the output.

    Parameters
    ----------
    tutorial
        A tutorial name (see :func:`list_tutorials`, e.g. ``"imposedShear"``)
        or the path of a case folder.
    dest
        The new case folder; must not exist unless ``overwrite``.
    overwrite
        Replace ``dest`` if it exists.

    Returns
    -------
    Path
        The new case folder.

    Raises
    ------
    CaseNotFoundError
        If ``tutorial`` is neither a tutorial name nor a case folder.
    FileExistsError
        If ``dest`` exists and ``overwrite`` is false.

    """
    src = Path(tutorial).expanduser()
    if not (src / "system" / "controlDict").is_file():
        named = tutorials_dir() / str(tutorial)
        if not (named / "system" / "controlDict").is_file():
            known = ", ".join(list_tutorials()) or "none found"
            raise CaseNotFoundError(
                f"{tutorial}: not a tutorial nor a case folder (tutorials: {known})"
            )
        src = named
    src = src.resolve()
    dst = Path(dest).expanduser().resolve()
    if dst.exists():
        if not overwrite:
            raise FileExistsError(f"{dst}: exists (choose another folder or overwrite)")
        shutil.rmtree(dst)
    has_orig = (src / "0.orig").is_dir()

    def ignore(folder: str, names: list[str]) -> set[str]:
        skip: set[str] = set()
        here = Path(folder)
        for n in names:
            if here == src:
                if _is_time_name(n) and not (n == "0" and not has_orig):
                    skip.add(n)
                elif (
                    n.startswith(("log.", "processor", "PyFoam"))
                    or n in {"VTK", "images", "postProcessing", "case.foam", "runs"}
                    or n.endswith((".foam", ".logfile", ".analyzed"))
                ):
                    skip.add(n)
            elif here == src / "constant" and n == "polyMesh":
                skip.add(n)
            elif here == src / "0" and n in {"lagrangian", "uniform"}:
                skip.add(n)
        return skip

    shutil.copytree(src, dst, ignore=ignore, symlinks=True)
    if has_orig:
        import foamlib

        foamlib.FoamCase(dst).restore_0_dir()
    return dst


# --------------------------------------------------------------------------- #
# dictionaries
# --------------------------------------------------------------------------- #
def read_dictionary(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read an OpenFOAM dictionary file into Python data (foamlib).

    Parameters
    ----------
    path
        The file.

    Returns
    -------
    dict
        Its entries without the ``FoamFile`` header: numbers, strings, bools,
        lists or numpy arrays, nested dicts.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        If it is not a valid OpenFOAM dictionary (the message names the file).

    """
    import foamlib

    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"{p}: no such file")
    try:
        data: dict[str, Any] = dict(foamlib.FoamFile(p).as_dict())  # type: ignore[arg-type]
    except Exception as exc:  # foamlib's decode error: make it one line
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ValueError(f"{p}: cannot be parsed ({first})") from exc
    data.pop("FoamFile", None)
    return data


def parse_value(text: str) -> Any:
    """Parse one OpenFOAM value written as text.

    Parameters
    ----------
    text
        E.g. ``"2e-5"``, ``"(0 10 0 0 0 0 0 0 0)"``, ``"fixed"``,
        ``"(viscousDrag dynamicDrag)"``, ``"{ type fixed; deltaT 1e-4; }"``.

    Returns
    -------
    Any
        A number, string, bool, list, numpy array or dict (foamlib's types).

    Raises
    ------
    ValueError
        If the text is not an OpenFOAM value.

    """
    import foamlib

    s = text.strip()
    if not s:
        raise ValueError("empty value")
    src = f"v {s}" if s.startswith("{") else f"v {s};"
    try:
        parsed: Any = foamlib.FoamFile.loads(src)
        return parsed["v"]
    except Exception as exc:
        raise ValueError(f"{text!r} is not an OpenFOAM value") from exc


def resolve_key(
    key: str, case: str | os.PathLike[str] | None = None
) -> tuple[str, tuple[str, ...]]:
    """Return the file and the keyword path of a parameter key.

    Parameters
    ----------
    key
        E.g. ``"flow.G"``, ``"fiberSets.horizontal.d"``, ``"controlDict.endTime"``.
    case
        Case folder: its fiberCloudProperties' own top-level keywords count too
        (see :func:`cloud_keywords`).

    Returns
    -------
    file : str
        Path relative to the case, e.g. ``"constant/fiberCloudProperties"``.
    keywords : tuple of str
        The keyword path inside the file, e.g. ``("flow", "G")``.

    Raises
    ------
    KeyError
        If the first component is neither a known file nor a top-level keyword
        of fiberCloudProperties.

    """
    parts = tuple(p for p in key.strip().split("."))
    if not parts or any(not p for p in parts):
        raise KeyError(f"'{key}': empty key component")
    head = parts[0]
    if head in DICTIONARY_FILES:
        if len(parts) < 2:
            raise KeyError(f"'{key}': give an entry of {head}, e.g. {head}.<keyword>")
        return DICTIONARY_FILES[head], parts[1:]
    known = cloud_keywords(case)
    if head in known:
        return CLOUD_PROPERTIES, parts
    allowed = ", ".join([*known, *DICTIONARY_FILES])
    raise KeyError(f"'{key}': unknown first component '{head}'; allowed: {allowed}")


def _normalise(value: Any) -> Any:
    """Python value to foamlib data: text parsed, tuples made lists."""
    if isinstance(value, str):
        return parse_value(value)
    if isinstance(value, tuple):
        return [_normalise(v) for v in value]
    if isinstance(value, list):
        return [_normalise(v) for v in value]
    if isinstance(value, Mapping):
        return {str(k): _normalise(v) for k, v in value.items()}
    if isinstance(value, np.generic):
        return value.item()
    return value


def expand_path(text: str, case: str | os.PathLike[str]) -> Path:
    """Return the path a file name of a case dictionary stands for.

    Parameters
    ----------
    text
        The name as written, e.g. ``"<constant>/fibres/S1e-2.dat"``:
        ``<constant>``, ``<system>``, ``<case>`` and ``$VARIABLES`` expanded
        (as OpenFOAM's ``fileName::expand``), relative names taken from the case.
    case
        Case folder.

    Returns
    -------
    Path
        The file.

    """
    root = Path(case)
    s = os.path.expandvars(text.strip().strip('"'))
    for tag, sub in (("<constant>", root / "constant"), ("<system>", root / "system")):
        s = s.replace(tag, str(sub))
    p = Path(s.replace("<case>", str(root)))
    return p if p.is_absolute() else root / p


def merged_set(props: Mapping[str, Any], name: str) -> tuple[dict[str, Any], set[str]]:
    """Return a fibre set's dictionary with ``fiberDefaults`` merged under it.

    Parameters
    ----------
    props
        The contents of ``constant/fiberCloudProperties``.
    name
        The fibre set (its keyword in ``fiberSets``).

    Returns
    -------
    entries : dict
        The set's entries; a set's own entry overrides the default.
    inherited : set of str
        The keywords that come from ``fiberDefaults``.

    """
    defaults = props.get("fiberDefaults") or {}
    own = props["fiberSets"][name]
    merged = dict(defaults) if isinstance(defaults, Mapping) else {}
    inherited = set(merged) - set(own)
    merged.update(own)
    return merged, inherited


def get_parameter(case: str | os.PathLike[str], key: str) -> Any:
    """Return the value of one entry of a case.

    Parameters
    ----------
    case
        Case folder.
    key
        Parameter key (see the module documentation), e.g. ``"flow.G"``.

    Returns
    -------
    Any
        The value (foamlib's types: numbers, strings, lists, numpy arrays, dicts).

    Raises
    ------
    KeyError
        If the key or the entry does not exist.

    """
    root = case_path(case)
    rel, keywords = resolve_key(key, root)
    data: Any = read_dictionary(root / rel)
    for i, k in enumerate(keywords):
        if not isinstance(data, Mapping) or k not in data:
            where = ".".join(keywords[:i]) or rel
            raise KeyError(f"'{key}': no entry '{k}' in {where} ({rel})")
        data = data[k]
    return data


_BLANK_WITH_SPACES = re.compile(rb"^[ \t]+$", re.MULTILINE)


def set_parameters(
    case: str | os.PathLike[str],
    values: Mapping[str, Any],
    *,
    validate: bool = True,
    env: Mapping[str, str] | None = None,
) -> list[str]:
    """Set entries of the case dictionaries in place, kept only if the case stays valid.

    The edited files replace the originals (atomically, per file); then the
    case is checked by the solver's own checker (:func:`foamfiber.validate_case`,
    which reads the files in place). When an edit fails or the checker refuses
    the edited case, the original files are restored byte for byte (also on
    KeyboardInterrupt). Comments, the banner, the alignment and the other
    entries of each file are kept (foamlib); an entry that does not exist yet
    is added.

    Parameters
    ----------
    case
        Case folder.
    values
        Parameter key to value, e.g.
        ``{"flow.G": [0, 10, 0, 0, 0, 0, 0, 0, 0], "fiberSets.horizontal.d": 2e-5,
        "controlDict.endTime": 0.1}``. A ``str`` value is read as OpenFOAM text
        (``"(0 10 0 0 0 0 0 0 0)"``, ``"fixed"``, ``"{ type fixed; deltaT 1e-4; }"``),
        tuples and lists become OpenFOAM lists.
    validate
        Check the edited case with ``checkFiberCloud`` (needs the build).
    env
        Environment of the checker (see :func:`foamfiber.run_application`).

    Returns
    -------
    list of str
        The checker's warnings on the edited case.

    Raises
    ------
    KeyError
        If a key is not understood.
    FileNotFoundError
        If the file of a key does not exist in the case.
    InvalidParameterError
        If the edited case is invalid (the files are restored then).

    """
    from foamfiber._validate import validate_case

    root = case_path(case)
    edits: dict[str, list[tuple[tuple[str, ...], Any]]] = {}
    for key, value in values.items():
        rel, keywords = resolve_key(key, root)
        try:
            data = _normalise(value)
        except ValueError as exc:
            raise ValueError(f"{key}: {exc}") from None
        edits.setdefault(rel, []).append((keywords, data))
    new: dict[Path, bytes] = {}
    for rel, entries in edits.items():
        path = root / rel
        if not path.is_file():
            raise FileNotFoundError(f"{path}: no such file")
        scratch = path.with_name(f".{path.name}.foamfiber-edit")
        original = path.read_bytes()
        contents = original
        try:
            for keywords, data in entries:
                contents = _edit(contents, keywords, data, scratch)
        finally:
            scratch.unlink(missing_ok=True)
        if not _BLANK_WITH_SPACES.search(original):
            # foamlib indents the blank line it adds before a new entry
            contents = _BLANK_WITH_SPACES.sub(b"", contents)
        new[path] = contents
    old = {path: path.read_bytes() for path in new}
    try:
        for path, contents in new.items():
            _write_atomic(path, contents)
        return validate_case(root, env=env) if validate else []
    except BaseException:
        for path, contents in old.items():
            _write_atomic(path, contents)
        raise


def _write_atomic(path: Path, contents: bytes) -> None:
    tmp = path.with_name(f".{path.name}.foamfiber-edit")
    tmp.write_bytes(contents)
    os.replace(tmp, path)


_COMMENT = re.compile(rb"//[^\n]*|/\*.*?\*/", re.DOTALL)
_ONE_ENTRY = re.compile(rb"([ \t]*)([^\s{};]+) (.*?;)(.*)$", re.DOTALL)
_OLD_ENTRY = re.compile(rb"[ \t]*([^\s{};]+)(\s+)")


def _keep_layout(old: bytes, new: bytes) -> bytes:
    """Restore what foamlib's rewrite of an entry drops.

    foamlib (public API) writes a replaced entry as ``keyword value;`` after a
    blank line. For each replaced entry this keeps the old spacing between
    keyword and value (the alignment), drops the added blank line, and keeps
    the comments that were inside the old value (in the new list, else above).
    """
    a, b = old.splitlines(keepends=True), new.splitlines(keepends=True)
    out: list[bytes] = []
    for tag, i1, i2, j1, j2 in difflib.SequenceMatcher(None, a, b, autojunk=False).get_opcodes():
        lines = b[j1:j2]
        if tag == "replace":
            while len(lines) > 1 and not lines[0].strip() and a[i1].strip():
                lines = lines[1:]
        m = _ONE_ENTRY.match(lines[0]) if tag == "replace" and len(lines) == 1 else None
        o = _OLD_ENTRY.match(b"".join(a[i1:i2])) if m else None
        if m is None or o is None or o.group(1) != m.group(2):
            out += lines
            continue
        indent, key, value, rest = m.groups()
        lost = [c.strip() for c in _COMMENT.findall(b"".join(a[i1:i2])) if c not in lines[0]]
        inner = indent + b"    "
        if lost and value.startswith(b"(") and value.endswith(b");"):
            body = b"".join(inner + c + b"\n" for c in lost)
            value = b"(\n" + body + inner + value[1:-2] + b"\n" + indent + b");"
            lost = []
        above = b"".join(indent + c + b"\n" for c in lost)
        out.append(above + indent + key + o.group(2) + value + rest)
    return b"".join(out)


def _edit(contents: bytes, keywords: tuple[str, ...], data: Any, scratch: Path) -> bytes:
    """Apply one edit to the text of a dictionary file."""
    import foamlib

    if isinstance(data, Mapping):
        existing: Any = foamlib.FoamFile.loads(contents) if keywords else None
        existing = existing.get(keywords[0]) if keywords else None
        for k in keywords[1:]:
            existing = existing.get(k) if isinstance(existing, Mapping) else None
        if isinstance(existing, Mapping):
            # Edit the dictionary entry by entry: its comments and layout stay
            for k, v in data.items():
                contents = _edit(contents, (*keywords, k), v, scratch)
            stale = [k for k in existing if k not in data]
            if stale:
                scratch.write_bytes(contents)
                ff = foamlib.FoamFile(scratch)
                with ff:
                    for k in stale:
                        del ff[keywords + (k,)]
                contents = scratch.read_bytes()
            return contents

    scratch.write_bytes(contents)
    with foamlib.FoamFile(scratch) as ff:
        _set_entry(ff, keywords, data)
    return _keep_layout(contents, scratch.read_bytes())


def _set_entry(ff: Any, keywords: tuple[str, ...], data: Any) -> None:
    """Set one entry, creating missing parent dictionaries."""
    for i in range(1, len(keywords)):
        parent = keywords[:i]
        if parent not in ff:
            ff[parent] = {}
    ff[keywords] = data
