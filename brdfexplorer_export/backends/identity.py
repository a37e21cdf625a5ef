"""What a compiler's output depends on besides the text it compiles, for the result
cache's keys: the files of the compiler or driver (their SHA-256, not a package
version that a rebuilt or swapped file keeps) and the environment variables that
change what Mesa or a vendor's compiler emits (`ACO_DEBUG=noopt` doubles RADV's
instruction count).

    identity.files(path, ...)     -> "sha256:<12 hex>:<12 hex>..."
    identity.environment(prefixes) -> "ACO_DEBUG=noopt;..." (sorted), or ""
"""
from __future__ import annotations

import hashlib
import os

_DIGESTS: dict = {}

# read by RADV, ACO, NIR and Mesa's loader: any of them can change the code
MESA_PREFIXES = ("ACO_", "RADV_", "MESA_", "NIR_", "AMD_", "VK_", "GALLIUM_", "LP_")
# read by Mesa's GL (llvmpipe) and its loaders
GL_PREFIXES = ("MESA_", "NIR_", "GALLIUM_", "GALLIVM_", "LP_", "LIBGL_", "EGL_", "ST_")
# read by NVRTC, ptxas and nvdisasm
NVIDIA_PREFIXES = ("CUDA_", "NVRTC_", "PTXAS_", "NV_")


def digest(path: str) -> str:
    """SHA-256 of a file (12 hex digits), recomputed when its size or time change;
    "missing" for a file that is not there."""
    try:
        st = os.stat(path)
    except OSError:
        return "missing"
    k = (os.path.realpath(path), st.st_size, st.st_mtime_ns, st.st_ino)
    if k not in _DIGESTS:
        h = hashlib.sha256()
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
        _DIGESTS[k] = h.hexdigest()[:12]
    return _DIGESTS[k]


def files(*paths) -> str:
    return "sha256:" + ":".join(digest(p) for p in paths if p)


def environment(prefixes, ignore=()) -> str:
    """The variables with one of prefixes (less those the caller sets itself), as
    one sorted string."""
    return ";".join(f"{k}={v}" for k, v in sorted(os.environ.items())
                    if k.startswith(tuple(prefixes)) and k not in ignore)


def loaded(names) -> str:
    """The SHA-256 of the shared libraries this process has loaded whose file names
    contain one of names (Mesa's driver: libgallium, *_dri.so), from /proc/self/maps."""
    try:
        with open("/proc/self/maps") as f:
            paths = sorted({line.split(None, 5)[-1].strip() for line in f
                            if "/" in line and any(n in line for n in names)})
    except OSError:
        return "unknown"
    return files(*paths)
