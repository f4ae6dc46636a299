"""The one reader of the FE text files (42 Flex and Node files, CalculiX .dat, .frd and .inp):
the text of a file, or an error that names the file and what is wrong with it as a whole
(missing, a folder, empty, binary data, not UTF-8), before a parser looks at its lines."""

from __future__ import annotations

from pathlib import Path

from .errors import FEDataError


def read_text(path: str | Path, what: str, error: type[Exception] = FEDataError,
              utf8: bool = True) -> str:
    """The text of ``path``; ``what`` names the file's kind in messages ('42 flex file').

    ``utf8``: refuse a file that is not UTF-8 (False: undecodable bytes are replaced, for
    solver output and decks whose comments may be in another encoding).

    Raises:
        error: the file is missing, a folder, unreadable, empty, holds NUL bytes (binary
            data) or, with ``utf8``, is not UTF-8 text.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise error(f'{path}: no such file (expected a {what})') from None
    except IsADirectoryError:
        raise error(f'{path}: is a folder, expected a {what}') from None
    except OSError as exc:
        raise error(f'{path}: cannot read the {what} ({exc.strerror or exc})') from None
    if not data.strip():
        raise error(f'{path}: empty file, expected a {what}')
    if b'\0' in data:
        line = data.count(b'\n', 0, data.index(b'\0')) + 1
        raise error(f'{path}:{line}: a NUL byte: binary data, expected a {what} (text)')
    try:
        return data.decode('utf-8')
    except UnicodeDecodeError as exc:
        if not utf8:
            return data.decode('utf-8', errors='replace')
        line = data.count(b'\n', 0, exc.start) + 1
        raise error(f'{path}:{line}: not UTF-8 text (byte 0x{data[exc.start]:02x}), expected '
                    f'a {what}') from None
