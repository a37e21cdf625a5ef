"""`brdfx cache info|clear`: where the result cache is, how big, and emptying it."""
from __future__ import annotations

import sqlite3

from .. import cache
from ..errors import BrdfxError
from .common import add_json, write_json


def add_commands(sub) -> None:
    p = sub.add_parser("cache", help="the result cache (compiler counts, errors, fits): "
                       "info or clear",
                       description="Compiler counts, float32 errors and fitted "
                       "coefficients are kept between runs in one SQLite file, in "
                       "$BRDFX_CACHE_DIR, else $XDG_CACHE_HOME/brdfexplorer_export, else "
                       "~/.cache/brdfexplorer_export. --no-cache on a command bypasses it.")
    p.add_argument("action", choices=("info", "clear"),
                   help="info: where, size, entries; clear: remove every entry")
    add_json(p)
    p.set_defaults(func=run_cache)


def run_cache(args) -> int:
    store = cache.store()
    try:
        if args.action == "clear":
            n = store.clear()
            print(f"cache {store.path}: " + ("damaged; the file is removed" if n is None
                                             else f"{n} entries removed"))
            return 0
        info = store.info()
    except cache.Unusable as exc:
        raise BrdfxError(f"cache {args.action}: {exc}") from None
    except (sqlite3.Error, OSError) as exc:
        raise BrdfxError(f"cache {args.action}: {exc}", store.path) from None
    if args.json:
        write_json(info, args.json)
        return 0
    kinds = ", ".join(f"{k} {n}" for k, n in info["kinds"].items()) or "none"
    print(f"cache: {info['path']}{'' if info['exists'] else ' (not created yet)'}\n"
          f"size: {info['bytes'] / 1e6:.2f} MB\nentries: {info['entries']} ({kinds})")
    return 0
