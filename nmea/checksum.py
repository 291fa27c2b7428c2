"""NMEA 0183 checksum, framing and verification.

The checksum is the XOR of every character between ``$`` and ``*`` (both
excluded), sent as two hexadecimal digits (NMEA 0183; Garmin GPS 15H/15L
Technical Specifications, section 3.1).
"""
from __future__ import annotations

import functools
import operator
import re

#: Longest sentence NMEA 0183 allows, counting ``$`` and ``<CR><LF>``
#: (Garmin GPS 15H/15L Technical Specifications, section 4.2.1).
MAX_SENTENCE_CHARS = 82

# A character that may not appear inside a body: anything outside printable ASCII
# (CR and LF included) and the delimiters $ * !.
_BAD_BODY_CHAR = re.compile(r"[^ -~]|[$*!]")


class NmeaError(ValueError):
    """A sentence or a sentence body that is not valid NMEA 0183."""


class ChecksumError(NmeaError):
    """The ``*hh`` checksum of a sentence does not match its body."""


def _check_body(body: str) -> None:
    if not isinstance(body, str):
        raise NmeaError(f"sentence body must be str, got {type(body).__name__}")
    # printable ASCII is exactly isascii() and isprintable(): a cheap first test.
    if body.isascii() and body.isprintable() and "$" not in body and "*" not in body and "!" not in body:
        return
    if bad := _BAD_BODY_CHAR.search(body):
        raise NmeaError(
            f"sentence body {body!r}: character {bad.group()!r} at index {bad.start()} is not "
            "printable ASCII or is a sentence delimiter ($ * ! CR LF)")


def checksum(body: str) -> str:
    """Checksum of a sentence body.

    Parameters
    ----------
    body : str
        The characters between ``$`` and ``*``, e.g. ``"GPVTG,000,T,,M,054.4,N,0100.8,K"``.

    Returns
    -------
    str
        Two upper-case hexadecimal digits.
    """
    _check_body(body)
    return f"{functools.reduce(operator.xor, body.encode('ascii'), 0):02X}"


def frame(body: str, *, max_chars: int | None = MAX_SENTENCE_CHARS) -> str:
    """Frame a body as a complete sentence ``$body*hh<CR><LF>``.

    Parameters
    ----------
    body : str
        The characters between ``$`` and ``*``.
    max_chars : int or None
        Longest sentence accepted (NMEA 0183: 82 characters including ``$``
        and CR LF); None disables the check, for deliberately malformed input.

    Returns
    -------
    str
        The sentence, ASCII, ending in ``"\\r\\n"``.
    """
    sentence = f"${body}*{checksum(body)}\r\n"
    if max_chars is not None and len(sentence) > max_chars:
        raise NmeaError(
            f"sentence {sentence!r} is {len(sentence)} characters long; NMEA 0183 "
            f"allows at most {max_chars}")
    return sentence


def verify(sentence: str | bytes) -> str:
    """Check a complete sentence and return its body.

    Parameters
    ----------
    sentence : str or bytes
        ``$body*hh`` with or without a trailing ``<CR><LF>``.

    Returns
    -------
    str
        The body (between ``$`` and ``*``).

    Raises
    ------
    ChecksumError
        The checksum field does not match the body.
    NmeaError
        The sentence is not framed as ``$...*hh``.
    """
    if isinstance(sentence, bytes):
        try:
            sentence = sentence.decode("ascii")
        except UnicodeDecodeError as exc:
            raise NmeaError(f"sentence {sentence!r} is not ASCII (byte {exc.start})") from None
    text = sentence[:-2] if sentence.endswith("\r\n") else sentence
    if not text.startswith("$"):
        raise NmeaError(f"sentence {sentence!r} does not start with '$'")
    star = text.rfind("*")
    if star < 0 or len(text) - star != 3:
        raise NmeaError(f"sentence {sentence!r} does not end in '*hh' (two hex digits)")
    body, given = text[1:star], text[star + 1:]
    if any(c not in "0123456789abcdefABCDEF" for c in given):
        raise NmeaError(f"sentence {sentence!r}: checksum field {given!r} is not two hex digits")
    expected = checksum(body)
    if given.upper() != expected:
        raise ChecksumError(
            f"sentence {sentence!r}: checksum *{given} does not match *{expected} "
            "computed from the body")
    return body
