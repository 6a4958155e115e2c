"""Files a command writes: never over one of its inputs, never half-written.

:func:`check_outputs` refuses, before anything is written, an output that is one of the command's
inputs or another of its outputs (the same file by real path or by inode, so symlinks and hard
links count); :func:`atomic_path` and :func:`atomic_write` write through a temp file in the
target's folder and one ``os.replace``, so a reader never sees half a file and a crash leaves the
old one. Every package's commands and figures use these (``benchmarks.harness`` re-exports them).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import Any, Iterable, Iterator, Mapping

from ltl_envs.errors import ParameterError

__all__ = ["check_outputs", "atomic_path", "atomic_write", "save_figure"]


def _identity(path: Path) -> tuple:
    """What makes two paths one file: the real path, and (device, inode) when it exists."""
    real = os.path.realpath(path)
    try:
        st = os.stat(real)
        return (real, (st.st_dev, st.st_ino))
    except OSError:
        return (real, None)


def _same(a: tuple, b: tuple) -> bool:
    return a[0] == b[0] or (a[1] is not None and a[1] == b[1])


def check_outputs(inputs: Mapping[str, "str | Path | None"], outputs: Mapping[str, "str | Path | None"], *,
                  folders: Iterable[str] = ()) -> None:
    """Refuse, before anything is written, an output that would destroy an input or another output.

    ``inputs`` and ``outputs`` map an option's name (``DB``, ``--csv``) to its path (``None``:
    not given). Two paths are one file when their real paths (symlinks resolved) or their
    (device, inode) pairs are equal (hard links). ``folders`` names the outputs that are folders
    of files (a figures ``--out``): one that is an existing file is refused; every other output
    is a file, refused when it is an existing folder. Raises
    :class:`~ltl_envs.errors.ParameterError` naming both options.

    >>> check_outputs({"DB": "r/s.sqlite"}, {"--csv": "r/../r/s.sqlite"})
    Traceback (most recent call last):
    ...
    ltl_envs.errors.ParameterError: --csv 'r/../r/s.sqlite' is the same file as DB 'r/s.sqlite': writing it would destroy DB; give another path
    """
    folders = set(folders)
    given_in = [(k, Path(v)) for k, v in inputs.items() if v is not None]
    given_out = [(k, Path(v)) for k, v in outputs.items() if v is not None]
    for k, p in given_out:
        if k in folders and p.exists() and not p.is_dir():
            raise ParameterError(f"{k} {str(p)!r} is a file, not a folder; give a folder for the outputs")
        if k not in folders and p.is_dir():
            raise ParameterError(f"{k} {str(p)!r} is a folder; give a file name")
    ids = {k: _identity(p) for k, p in given_in + given_out}
    for i, (k, p) in enumerate(given_out):
        for other, q in given_in + given_out[:i]:
            if _same(ids[k], ids[other]):
                raise ParameterError(f"{k} {str(p)!r} is the same file as {other} {str(q)!r}: writing it "
                                     f"would destroy {other}; give another path")


@contextlib.contextmanager
def atomic_path(path: "str | Path", *, parents: bool = True) -> Iterator[Path]:
    """A temp file's path in ``path``'s folder (created if missing, unless ``parents=False``); on success it replaces
    ``path`` at once (``os.replace``), on an error it is removed and ``path`` is left as it was.

    Writing through a symlink replaces the link's target (the real path), never the link.

    >>> import tempfile, os
    >>> d = tempfile.mkdtemp(); target = os.path.join(d, "t.txt")
    >>> with atomic_path(target) as tmp:
    ...     _ = tmp.write_text("new")
    >>> open(target).read(), sorted(os.listdir(d))
    ('new', ['t.txt'])
    """
    target = Path(os.path.realpath(path))
    if target.is_dir():
        raise ParameterError(f"{str(path)!r} is a folder; give a file name")
    try:
        if parents:
            target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name[:60]}.", suffix=".tmp", dir=target.parent)
    except OSError as exc:
        raise ParameterError(f"cannot write {str(path)!r} ({exc.strerror or exc})") from None
    os.close(fd)
    try:
        yield Path(tmp)
        try:  # mkstemp's file is private (0600): give it the target's mode, or the umask's default
            mode = os.stat(target).st_mode & 0o7777
        except OSError:
            umask = os.umask(0)
            os.umask(umask)
            mode = 0o666 & ~umask
        os.chmod(tmp, mode)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def atomic_write(path: "str | Path", data: "str | bytes", *, encoding: str = "utf-8", parents: bool = True) -> Path:
    """Write ``data`` (text or bytes) to ``path`` through :func:`atomic_path`; returns ``path``."""
    with atomic_path(path, parents=parents) as tmp:
        if isinstance(data, bytes):
            tmp.write_bytes(data)
        else:
            tmp.write_text(data, encoding=encoding)
    return Path(path)


def save_figure(fig: Any, path: "str | Path", *, dpi: int = 110, tight: bool = False) -> Path:
    """Write the matplotlib figure ``fig`` to ``path`` as a PNG through :func:`atomic_path` (a
    half-written picture never replaces the old one); ``tight`` crops to the drawn content
    (``bbox_inches="tight"``, e.g. a legend below the axes). The caller closes ``fig``."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png", **({"bbox_inches": "tight"} if tight else {}))
    return Path(path)
