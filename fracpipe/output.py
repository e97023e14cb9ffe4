"""Files the package writes: one output-path policy, and atomic replacement.

No data is lost: a file is replaced whole or not at all.  Every CSV and figure that
``fracpipe`` or its command line writes goes to a temporary file in the destination's folder
and is moved into place with :func:`os.replace` only when complete; on any failure, an
interrupt included, the temporary file is removed and the old file is untouched.

The policy, checked before anything is computed (:func:`check_path`): the destination is a
regular file or does not exist yet, in an existing, writable folder; an empty name, a name
ending in a path separator, a folder, a FIFO, a device or a socket are refused.  An
``OSError`` while writing (a full disk, a file-size limit) becomes one ``OSError`` naming the
option and the system's reason.
"""
from __future__ import annotations

import contextlib
import os
import stat
import tempfile

from . import checks

__all__ = ["check_path", "atomic", "write_text", "deliver"]


def check_path(path, name="path") -> str:
    """Check that ``path`` may be written as a file, before any long computation; return it.

    Raises
    ------
    ValueError
        An empty name, a trailing separator, a folder, an existing file that is not a regular
        one (FIFO, device, socket), a missing or unwritable folder, or an unwritable file.
    """
    try:
        path = os.fspath(path)
    except TypeError:
        raise ValueError(f"{name} must be a file name (str or path-like), got {type(path).__name__}") from None
    if not isinstance(path, str):
        path = os.fsdecode(path)
    if not path:
        raise ValueError(f"{name}='' is not a file name")
    if "\0" in path:
        raise ValueError(f"{name}={path!r} contains a NUL character, which no file name can hold")
    if path.endswith(("/", os.sep)) or (os.altsep and path.endswith(os.altsep)):
        raise ValueError(f"{name}={path!r} ends in a path separator: give a file name, not a folder")
    if os.path.isdir(path):
        raise ValueError(f"{name}={path!r} is a directory: give a file name")
    if os.path.lexists(path):
        try:
            mode = os.stat(path).st_mode
        except OSError as e:
            raise ValueError(f"{name}={path!r} cannot be inspected: {e.strerror}") from None
        if not stat.S_ISREG(mode):
            kind = ("a FIFO" if stat.S_ISFIFO(mode) else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode)
                    else "a socket" if stat.S_ISSOCK(mode) else "not a regular file")
            raise ValueError(f"{name}={path!r} is {kind}: only regular files are written")
        if not os.access(path, os.W_OK):
            raise ValueError(f"{name}={path!r} exists and is not writable")
    # the folder as the system resolves it, "sub/.." included (abspath would drop a missing sub)
    parent = os.path.dirname(path) or os.curdir
    shown = parent if os.path.isabs(parent) else os.path.join(os.getcwd(), parent)
    if not os.path.isdir(parent):
        raise ValueError(f"{name}={path!r}: the directory {shown!r} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ValueError(f"{name}={path!r}: the directory {shown!r} is not writable")
    try:
        longest = os.pathconf(parent, "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):
        longest = 255
    if len(os.fsencode(os.path.basename(path))) > longest:
        raise ValueError(f"{name}={path!r}: the file name is longer than the {longest} bytes its folder allows")
    return path


@contextlib.contextmanager
def atomic(path, name="path", binary=False):
    """A file object for writing ``path`` whole or not at all (module text).

    The destination is checked (:func:`check_path`); a symbolic link to a regular file is
    written through (its target is replaced).  The new file gets the old one's permissions,
    or the usual ones for a new file.
    """
    path = check_path(path, name)
    target = os.path.realpath(path) if os.path.islink(path) else path
    folder = os.path.dirname(os.path.abspath(target))
    try:
        # (the start of the name only: a name near the folder's limit leaves room for the suffixes)
        fd, tmp = tempfile.mkstemp(prefix=f".{os.path.basename(target)[:64]}.", suffix=".part", dir=folder)
    except OSError as e:
        raise OSError(e.errno, f"{name}={path!r} could not be written: {e.strerror}") from None
    try:
        try:
            mode = stat.S_IMODE(os.stat(target).st_mode) if os.path.exists(target) else 0o666 & ~_umask()
            os.chmod(tmp, mode)
            with os.fdopen(fd, "wb" if binary else "w", encoding=None if binary else "utf-8") as fh:
                fd = None
                yield fh
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, target)
            tmp = None
        except OSError as e:
            raise OSError(e.errno, f"{name}={path!r} could not be written: {e.strerror or e}") from None
    finally:
        if fd is not None:
            with contextlib.suppress(OSError):
                os.close(fd)
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


def write_text(path, text, name="path"):
    """Write ``text`` (a string) to ``path`` atomically (:func:`atomic`)."""
    checks.text(text, "text", none=False)
    with atomic(path, name) as fh:
        fh.write(text)


def deliver(text, path, name="path"):
    """What every ``to_csv`` does with its text: return it (``path`` None), write it to a file
    object, or write the file ``path`` atomically."""
    if path is None:
        return text
    if hasattr(path, "write"):
        path.write(text)
        return None
    write_text(path, text, name)
    return None


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask
