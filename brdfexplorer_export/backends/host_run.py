"""Runs one entry of a host-built translation, in a child process of brdfx (host.py).

    python -I -S host_run.py LIB.so SHA256 SYMBOL COUNT NPARAMS < dirs params > out

ctypes alone (no NumPy, no package import): it starts in a few milliseconds. The
object's folder is checked to be this user's alone, and the object is read once
through one descriptor, its SHA-256 checked, and that same descriptor loaded: what
is loaded is what brdfx built. Directions (COUNT x 15 float32) and parameters (NPARAMS
float32) come on stdin; COUNT x 3 float32 go to stdout. A crash of the code ends only
this process.
"""
import ctypes
import hashlib
import os
import stat
import sys


def private(path: str) -> str | None:
    """Why path and its folder are not this user's alone (None: they are): host.py
    made the folder 0700; checked again here, where the object is loaded."""
    folder = os.path.dirname(os.path.abspath(path))
    d, f = os.lstat(folder), os.lstat(path)
    if not stat.S_ISDIR(d.st_mode) or d.st_uid != os.getuid() or d.st_mode & 0o077:
        return f"{folder} is not a folder of this user's alone"
    if not stat.S_ISREG(f.st_mode) or f.st_uid != os.getuid():
        return f"{path} is not a plain file of this user's"
    return None


def main(argv) -> int:
    path, digest, symbol = argv[1], argv[2], argv[3]
    count, nparams = int(argv[4]), int(argv[5])
    why = private(path)
    if why:
        print(f"{why}; not loaded", file=sys.stderr)
        return 3
    # the bytes hashed are the bytes loaded: dlopen the descriptor that was read
    fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW)
    with os.fdopen(fd, "rb", closefd=False) as f:
        if hashlib.sha256(f.read()).hexdigest() != digest:
            print("the shared object changed after it was built; not loaded",
                  file=sys.stderr)
            return 3
    data = sys.stdin.buffer.read()
    if len(data) != 4 * (15 * count + nparams):
        print("short input", file=sys.stderr)
        return 3
    dirs = (ctypes.c_float * (15 * count)).from_buffer_copy(data, 0)
    params = (ctypes.c_float * nparams).from_buffer_copy(data, 60 * count)
    out = (ctypes.c_float * (3 * count))()
    fn = getattr(ctypes.CDLL(f"/proc/self/fd/{fd}"), symbol)
    fn.restype = None
    fn.argtypes = [ctypes.c_int] + [ctypes.c_void_p] * 3
    fn(count, dirs, params, out)
    sys.stdout.buffer.write(bytes(out))
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
