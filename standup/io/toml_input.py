"""Reading a TOML input file, with one-line InputErrors naming the file."""

from __future__ import annotations

from pathlib import Path

import tomllib

from standup.io.exceptions import InputError


def read_toml(path: str | Path, missing: str = "no such file") -> dict:
    """Parse the TOML file at ``path``; InputError(path, ``missing``) when it does not exist,
    and one naming the problem when it is not valid UTF-8 TOML."""
    path = Path(path)
    if not path.is_file():
        raise InputError(path, missing)
    try:
        return tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise InputError(path, f"not valid TOML ({exc})") from None
    except UnicodeDecodeError:
        raise InputError(path, "not a text file") from None
