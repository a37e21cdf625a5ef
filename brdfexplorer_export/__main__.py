import os
import signal
import sys


def _starting(signum, frame):
    # before main() takes the signals over (cli/process.py): nothing is written yet
    os.write(2, b"brdfx: interrupted\n" if signum == signal.SIGINT
             else b"brdfx: terminated\n")
    os._exit(130 if signum == signal.SIGINT else 143)


signal.signal(signal.SIGINT, _starting)
signal.signal(signal.SIGTERM, _starting)

from .cli import main  # noqa: E402  (after the handlers: Ctrl-C here is one line too)

sys.exit(main())
