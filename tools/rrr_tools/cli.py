"""What every rrr-tools program does at its edges: typed, range-checked arguments for argparse,
user errors as one line and exit 2 (never a traceback), outputs written beside their name and
renamed into place when complete, special files refused."""
import argparse
import contextlib
import math
import os
import stat
import sys
import tempfile


class Parser(argparse.ArgumentParser):
    """argparse with a one-line refusal: '<prog>: <what is wrong> (see --help)', exit 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: {message} (see --help)\n")


class UserError(Exception):
    """A problem with what the user gave (a path, a file's contents): a message, exit 2."""


def number(lo=-math.inf, hi=math.inf, what="a number"):
    """argparse type: a finite float in [lo, hi]."""
    def parse(s):
        try:
            v = float(s)
        except ValueError:
            v = math.nan
        if not math.isfinite(v) or not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"'{s}': expected {what}, a finite number from {lo:g} to {hi:g}")
        return v
    return parse


def whole(lo, hi, what="a whole number"):
    """argparse type: an int in [lo, hi], decimal digits only."""
    def parse(s):
        ok = s.isdigit() and s.isascii()
        v = int(s) if ok else None
        if v is None or not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"'{s}': expected {what} from {lo} to {hi}")
        return v
    return parse


def run(prog, main, argv=None):
    """main(argv) with the errors a user can cause turned into one line on stderr and exit 2."""
    try:
        return main(argv)
    except UserError as e:
        print(f"{prog}: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130


def input_file(path, what="input"):
    """A regular file to read (a FIFO or a device would not end): UserError otherwise."""
    try:
        st = os.stat(path)
    except OSError as e:
        raise UserError(f"{path}: {e.strerror}") from None
    if stat.S_ISDIR(st.st_mode):
        raise UserError(f"{path}: is a directory (expected the {what} file)")
    if not stat.S_ISREG(st.st_mode):
        raise UserError(f"{path}: not a regular file (a FIFO, a device or a socket: refused)")
    return path


def check_output(path, opt="-o"):
    """A path to write a file to: not a directory, a symlink or a special file; its folder exists."""
    if not path:
        raise UserError(f"{opt}: an empty path")
    try:
        st = os.lstat(path)
    except (FileNotFoundError, NotADirectoryError):
        st = None
    except OSError as e:
        raise UserError(f"{opt} {path}: {e.strerror}") from None
    if st is not None:
        if stat.S_ISLNK(st.st_mode):
            raise UserError(f"{opt} {path}: is a symbolic link (refused: name the file itself)")
        if stat.S_ISDIR(st.st_mode):
            raise UserError(f"{opt} {path}: is a directory (expected a file name)")
        if not stat.S_ISREG(st.st_mode):
            raise UserError(f"{opt} {path}: not a regular file (a FIFO, a device or a socket: refused)")
    folder = os.path.dirname(path) or "."
    if not os.path.isdir(folder):
        raise UserError(f"{opt} {path}: the folder {folder} does not exist or is not a folder")
    return path


def check_output_dir(path, opt="-o"):
    """A folder to write files into: created if missing; an existing non-folder is refused."""
    if os.path.lexists(path) and not os.path.isdir(path):
        raise UserError(f"{opt} {path}: exists and is not a folder")
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as e:
        raise UserError(f"{opt} {path}: {e.strerror}") from None
    return path


@contextlib.contextmanager
def atomic_output(path, opt="-o", mode="w"):
    """Write to a temporary file beside path; renamed into place only when the block completes
    (flushed and synced); on any error nothing is left and a write error is a UserError."""
    check_output(path, opt)
    folder = os.path.dirname(path) or "."
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", dir=folder)
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.fchmod(fd, 0o666 & ~umask)
        with os.fdopen(fd, mode) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as e:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise UserError(f"{opt} {path}: write failed: {e.strerror or e} (nothing written)") from None
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
