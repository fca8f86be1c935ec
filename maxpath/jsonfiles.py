"""Small JSON files maxpath reads besides scenes (--map files, self-test manifests, batch
reports and records): a regular file of bounded size, UTF-8, JSON of sane depth; anything
else is a one-line error naming the file (a FIFO would block the read, /dev/zero never ends)."""
from __future__ import annotations

import json
import os
import stat

from .errors import MaxpathError

MAX_JSON_FILE = 256 << 20  # bytes: far above any map, manifest or report


def read_json_file(path: str, what: str, limit: int = MAX_JSON_FILE):
    """The JSON value in ``path``; ``what`` names the file's role in messages ("--map")."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise MaxpathError(f"{path}: {what}: no such file") from None
    except OSError as e:
        raise MaxpathError(f"{path}: {what}: cannot read: {e.strerror or e}") from None
    if not stat.S_ISREG(st.st_mode):
        raise MaxpathError(f"{path}: {what}: not a regular file (a device, a pipe or a folder)")
    if st.st_size > limit:
        raise MaxpathError(f"{path}: {what}: larger than {limit:,} bytes")
    try:
        with open(path, "rb") as fh:
            text = fh.read().decode("utf-8-sig")
        return json.loads(text)
    except OSError as e:
        raise MaxpathError(f"{path}: {what}: cannot read: {e.strerror or e}") from None
    except UnicodeDecodeError:
        raise MaxpathError(f"{path}: {what}: not UTF-8 text") from None
    except RecursionError:
        raise MaxpathError(f"{path}: {what}: JSON nested too deeply") from None
    except ValueError as e:
        raise MaxpathError(f"{path}: {what}: not JSON ({str(e)[:200]})") from None
