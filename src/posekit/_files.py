"""Writing a file so that it appears whole or not at all (the bottom layer, like ``_array``)."""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import os
import shutil
import signal
import tempfile
import threading
import uuid
from collections.abc import Iterator
from pathlib import Path

__all__ = ["remove_path", "replaced_atomically", "swap_folder_in"]


@contextlib.contextmanager
def replaced_atomically(dest: Path, *, suffix: str = ".part") -> Iterator[Path]:
    """A temporary path next to ``dest`` to write to; renamed onto ``dest`` when the block
    succeeds, removed when it fails (any exception, Ctrl-C included), so ``dest`` is never
    half written and an existing one stays untouched on failure.

    The file gets the permissions of the file it replaces (0666 less the umask for a new one,
    as a plain ``open`` would give); a symlinked ``dest`` replaces the file it points to.
    ``suffix`` ends the temporary name (a writer that picks its format from it needs ``dest``'s).
    The folder is synced after the rename (the file's own data is the writer's to sync), so
    a power cut after the block leaves the new file, not the old one. OSErrors (no
    permission, a full disk) propagate.
    """
    if dest.is_symlink():
        dest = Path(os.path.realpath(dest))
    tmp: Path | None = None
    try:
        with _signals_held():  # no Ctrl-C / SIGTERM between creating the file and naming it
            fd, name = _mkstemp(dest, suffix)
            tmp = Path(name)
        os.close(fd)
        os.chmod(tmp, _mode_for(dest))  # mkstemp makes 0600
        yield tmp
        os.replace(tmp, dest)
        _sync_folder(dest.parent)  # the rename itself on disk, as the Zarr stores' swap is
    except BaseException:
        if tmp is not None:
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()
        raise


def _sync_folder(folder: Path) -> None:
    """fsync ``folder`` (its entries, the rename); a no-op where folders cannot be opened
    (Windows)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:  # a file system that cannot sync a folder: nothing more to do
        pass
    finally:
        os.close(fd)


def _mkstemp(dest: Path, suffix: str) -> tuple[int, str]:
    """The temporary next to ``dest``; an OSError (no folder, no permission) names ``dest``,
    the path the caller knows, not the temporary's."""
    try:
        return tempfile.mkstemp(dir=dest.parent, prefix=f".{dest.name}.", suffix=suffix)
    except OSError as exc:
        raise type(exc)(exc.errno, exc.strerror, str(dest)) from None


_HELD = [getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, n)]


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Interrupting signals that arrive in the block are recorded and raised again when it
    is left, so their handlers run in the caller's ``try`` (which removes the file). Only the
    main thread sets handlers (elsewhere a no-op); ignored signals stay ignored."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    before = {}
    for s in _HELD:
        if signal.getsignal(s) is not signal.SIG_IGN:
            before[s] = signal.signal(s, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        for s, handler in before.items():
            signal.signal(s, handler)
        for s in caught:
            signal.raise_signal(s)


def _mode_for(dest: Path) -> int:
    """The permissions of the file being replaced, or 0666 less the umask for a new one."""
    try:
        return dest.stat().st_mode & 0o777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def swap_folder_in(tmp: Path, dest: Path) -> None:
    """Put the folder ``tmp`` (a complete Zarr store) at ``dest``; an existing ``dest`` (a
    store or a file) is removed once the new one is in place (one atomic exchange where the
    system has it, else a rename aside and back on failure); the parent folder synced."""
    if not (dest.exists() or dest.is_symlink()):
        os.rename(tmp, dest)
    elif _exchange(tmp, dest):
        remove_path(tmp)  # the old store, swapped out
    else:
        old = dest.with_name(f".{dest.name}.{uuid.uuid4().hex}.old")
        os.rename(dest, old)
        try:
            os.rename(tmp, dest)
        except OSError:
            os.rename(old, dest)
            raise
        remove_path(old)
    _sync_folder(dest.parent)


def remove_path(path: Path) -> None:
    """``path`` removed: a folder with everything in it, a file or a link; gone already is fine."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        with contextlib.suppress(FileNotFoundError):
            path.unlink()


def _exchange(a: Path, b: Path) -> bool:
    """Swap ``a`` and ``b`` in one step (Linux renameat2 RENAME_EXCHANGE); False where the
    system or the file system lacks it."""
    libc_name = ctypes.util.find_library("c")
    if libc_name is None:
        return False
    libc = ctypes.CDLL(libc_name, use_errno=True)
    renameat2 = getattr(libc, "renameat2", None)
    if renameat2 is None:
        return False
    at_fdcwd, rename_exchange = -100, 2
    done = renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange)
    return bool(done == 0)
