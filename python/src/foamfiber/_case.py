"""Case set-up: copy a tutorial, read and edit the case dictionaries in place (foamlib).

Parameter keys name one entry, components separated by dots; the first is a
file or a top-level keyword of ``constant/fiberCloudProperties``:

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
import stat
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from foamfiber._paths import CaseNotFoundError, case_path, expand_user
from foamfiber._validate import validate_case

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
    """Return the top-level keywords of ``etc/caseDicts/fiberCloudProperties`` and the case's."""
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


def tutorials_dir() -> Path:
    """Return ``$FOAM_TUTORIALS`` if it holds foamfiber's tutorials, else the source tree's."""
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


#: Marker file written by :func:`new_case` into every case it makes: only such a
#: folder may be replaced by ``overwrite``
NEW_CASE_MARKER = ".foamfiber-case"

#: Lock file of a running ``foamfiber run`` (foamfiber._run), never copied
RUN_LOCK = ".foamfiber-run.lock"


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
    """Create a case by copying a tutorial (or any case) without its run output.

    Time folders, ``log.*``, ``VTK``, ``images``, ``postProcessing``,
    ``processor*`` and ``constant/polyMesh`` stay behind; ``0`` is restored from
    ``0.orig`` (foamlib). Not foamlib's ``clone``, which copies the output.

    Parameters
    ----------
    tutorial
        A tutorial name (:func:`list_tutorials`) or a case folder.
    dest
        The new case folder; must not exist unless ``overwrite``. A leading
        ``~`` or ``~user`` is expanded as a shell does, nowhere else.
    overwrite
        Replace ``dest`` if it exists and is a case made by this function: a
        folder (not a symbolic link) with the marker file ``.foamfiber-case``
        that :func:`new_case` writes, other than the source and not holding it.
        Any other folder is refused (it may be a user's own case or data).

    Returns
    -------
    Path
        The new case folder.

    Raises
    ------
    CaseNotFoundError
        If ``tutorial`` is neither a tutorial name nor a case folder.
    FileExistsError
        If ``dest`` exists and ``overwrite`` is false, or ``dest`` is not a case
        made by :func:`new_case`, or is (or holds) the source.

    """
    src = expand_user(tutorial)
    if not (src / "system" / "controlDict").is_file():
        named = tutorials_dir() / str(tutorial)
        if not (named / "system" / "controlDict").is_file():
            known = ", ".join(list_tutorials()) or "none found"
            raise CaseNotFoundError(
                f"{tutorial}: not a tutorial nor a case folder (tutorials: {known})"
            )
        src = named
    src = src.resolve()
    given = expand_user(dest).absolute()
    dst = given.resolve()
    if given.is_symlink():
        raise FileExistsError(
            f"{given}: is a symbolic link (to {os.readlink(given)}): not replaced; "
            "choose another folder"
        )
    if dst.exists():
        if not overwrite:
            raise FileExistsError(f"{dst}: exists (choose another folder or overwrite)")
        _check_replaceable(dst, src)
        shutil.rmtree(dst)
    has_orig = (src / "0.orig").is_dir()

    def ignore(folder: str, names: list[str]) -> set[str]:
        skip: set[str] = set()
        here = Path(folder)
        for n in names:
            if here == src:
                if _is_time_name(n) and not (n == "0" and not has_orig):
                    skip.add(n)
                elif n in {NEW_CASE_MARKER, RUN_LOCK} or (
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
    with open(dst / NEW_CASE_MARKER, "x", encoding="utf-8") as fh:
        fh.write(
            f"Made by 'foamfiber new' from {src}: 'foamfiber new --overwrite' may "
            "replace this folder (it replaces no folder without this file)\n"
        )
    if has_orig:
        import foamlib

        foamlib.FoamCase(dst).restore_0_dir()
    return dst


def _run_holds(lock: Path) -> bool:
    """Return whether a running ``foamfiber run`` holds the lock file ``lock`` (its flock)."""
    import fcntl

    try:
        fd = os.open(lock, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    finally:
        os.close(fd)
    return False


def _check_replaceable(dst: Path, src: Path) -> None:
    """Raise FileExistsError unless ``dst`` is a case folder :func:`new_case` made."""
    if dst == src or dst in src.parents:
        raise FileExistsError(
            f"{dst}: is the source {src}"
            + ("" if dst == src else "'s parent")
            + ": not replaced (choose another destination)"
        )
    if _run_holds(dst / RUN_LOCK):
        raise FileExistsError(
            f"{dst}: a run is running on this case (its lock {dst / RUN_LOCK} is held): "
            "not replaced; wait for the run to end or stop it"
        )
    marker = dst / NEW_CASE_MARKER
    if not dst.is_dir() or marker.is_symlink() or not marker.is_file():
        what = "a folder" if dst.is_dir() else "a file"
        raise FileExistsError(
            f"{dst}: exists and is {what} not made by 'foamfiber new' (no {NEW_CASE_MARKER} "
            "marker in it): not replaced, as it may hold your own data; remove it yourself "
            "or choose another destination"
        )


def read_dictionary(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read an OpenFOAM dictionary file into foamlib's Python data, without ``FoamFile``.

    Raises FileNotFoundError, or ValueError naming the file if it does not parse.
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
    """Parse one OpenFOAM value (``"2e-5"``, ``"(0 10 0)"``, ``"{ type fixed; }"``; foamlib).

    Raises ValueError if the text is not an OpenFOAM value.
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
        Case folder: its fiberCloudProperties' own top-level keywords count too.

    Returns
    -------
    file : str
        Path relative to the case, e.g. ``"constant/fiberCloudProperties"``.
    keywords : tuple of str
        The keyword path inside the file, e.g. ``("flow", "G")``.

    Raises
    ------
    KeyError
        If the first component is unknown (the message lists the allowed ones).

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
    if isinstance(value, (tuple, list)):
        return [_normalise(v) for v in value]
    if isinstance(value, Mapping):
        return {str(k): _normalise(v) for k, v in value.items()}
    if isinstance(value, np.generic):
        return value.item()
    return value


def expand_path(text: str, case: str | os.PathLike[str]) -> Path:
    """Return the file a name in a case dictionary stands for (OpenFOAM's ``fileName::expand``).

    ``<constant>``, ``<system>``, ``<case>`` and ``$VARIABLES`` are expanded;
    a relative name is taken from the case.
    """
    root = Path(case)
    s = os.path.expandvars(text.strip().strip('"'))
    for tag, sub in (("<constant>", root / "constant"), ("<system>", root / "system")):
        s = s.replace(tag, str(sub))
    p = Path(s.replace("<case>", str(root)))
    return p if p.is_absolute() else root / p


def merged_set(props: Mapping[str, Any], name: str) -> tuple[dict[str, Any], set[str]]:
    """Return a fibre set's dictionary with ``fiberDefaults`` merged under it.

    Returns
    -------
    entries : dict
        The set ``name``'s entries of ``props`` (fiberCloudProperties) over the defaults.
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

    Each file is replaced atomically, then the case is checked
    (:func:`foamfiber.validate_case`); on a failure or a refusal (or
    KeyboardInterrupt) the originals are restored byte for byte. Comments,
    alignment and other entries are kept; a missing entry is added.

    Parameters
    ----------
    case
        Case folder.
    values
        Key to value, e.g. ``{"flow.G": [0, 10, 0, 0, 0, 0, 0, 0, 0]}``; a
        ``str`` is OpenFOAM text (:func:`parse_value`), tuples are lists.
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
    KeyError, FileNotFoundError
        If a key is not understood or its file does not exist.
    InvalidParameterError
        If the edited case is invalid (the files are restored then).

    """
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
        original = path.read_bytes()
        contents = original
        # foamlib edits a file: a copy in a private folder (mode 0700, a name
        # nobody can predict), never a fixed name in the case
        with tempfile.TemporaryDirectory(prefix="foamfiber-edit-") as private:
            scratch = Path(private) / path.name
            for keywords, data in entries:
                contents = _edit(contents, keywords, data, scratch)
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
    """Replace ``path`` by ``contents`` atomically, keeping its permissions.

    The new contents go to a file created exclusively (:func:`tempfile.mkstemp`,
    an unpredictable name) in the same folder, then renamed over ``path``; no
    existing file or symbolic link is ever opened for writing.
    """
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".foamfiber-edit")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(contents)
            os.fchmod(fh.fileno(), stat.S_IMODE(path.stat().st_mode))
        os.replace(name, path)
    except BaseException:
        Path(name).unlink(missing_ok=True)
        raise


_COMMENT = re.compile(rb"//[^\n]*|/\*.*?\*/", re.DOTALL)
_ONE_ENTRY = re.compile(rb"([ \t]*)([^\s{};]+) (.*?;)(.*)$", re.DOTALL)
_OLD_ENTRY = re.compile(rb"[ \t]*([^\s{};]+)(\s+)")


def _keep_layout(old: bytes, new: bytes) -> bytes:
    """Restore the alignment, blank lines and inner comments foamlib's rewrite of an entry drops."""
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
