"""Runs one entry of a host-built translation, in a child process of brdfx (host.py).

    python -I -S host_run.py LIB.so SHA256 SYMBOL COUNT NPARAMS < dirs params > out

ctypes alone (no NumPy, no package import): it starts in a few milliseconds. The
object's SHA-256 is checked again here, just before it is loaded: what is loaded is
what brdfx built. Directions (COUNT x 15 float32) and parameters (NPARAMS float32)
come on stdin; COUNT x 3 float32 go to stdout. A crash of the code ends only this
process.
"""
import ctypes
import hashlib
import sys


def main(argv) -> int:
    path, digest, symbol = argv[1], argv[2], argv[3]
    count, nparams = int(argv[4]), int(argv[5])
    with open(path, "rb") as f:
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
    fn = getattr(ctypes.CDLL(path), symbol)
    fn.restype = None
    fn.argtypes = [ctypes.c_int] + [ctypes.c_void_p] * 3
    fn(count, dirs, params, out)
    sys.stdout.buffer.write(bytes(out))
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
