"""The target compiler's types on the host: a pass over the preprocessed firmware.

IAR EW430 (the thesis firmware's compiler, default options) has a 16-bit ``int``, a
32-bit ``long`` and a 32-bit ``double`` (``--double=32``). The host's gcc has 32, 64
and 64 bits and no option to change them, so after preprocessing (the firmware's own
headers and the shim's included, all written for the target) each run of declaration
specifiers is rewritten to the host type of the same width and signedness:

================================  ==========================
target                            host
================================  ==========================
``int``, ``signed``, ``unsigned``  ``short`` (16 bits)
``long``, ``long int``            ``int`` (32 bits)
``long long``                     ``long long`` (64 bits)
``double``, ``long double``       ``float`` (binary32)
================================  ==========================

Only whole specifier tokens change, so line numbers stay (columns may move by a few
characters on a changed line). What the pass cannot give: integer promotion still
widens a 16-bit operand to the host's 32-bit int inside an expression, so an
intermediate result that overflows 16 bits on the target does not here (docs/
native-board.md, "What a host build cannot reproduce").

The same pass finds the interrupt service routines: ``#pragma vector=NAME`` before a
function (IAR) and ``__attribute__((interrupt(NUMBER)))`` on one (msp430-gcc).
"""
from __future__ import annotations

import ast
import re
from dataclasses import dataclass

from firmware_model.native.shim import vector_number

_TOKEN = re.compile(rb"""
    (?P<marker>^[ \t]*\#[^\n]*)                                 # line markers, pragmas
  | (?P<string>(?:u8|u|U|L)?"(?:\\.|[^"\\\n])*")
  | (?P<char>(?:u|U|L)?'(?:\\.|[^'\\\n])*')
  | (?P<ident>[A-Za-z_][A-Za-z_0-9]*)
  | (?P<number>\.?[0-9](?:[eEpP][+-]|[A-Za-z0-9_.])*)
  | (?P<space>[ \t\r\n\f\v]+)
  | (?P<punct>.)
""", re.VERBOSE | re.MULTILINE | re.DOTALL)

_BASIC = {b"int", b"long", b"short", b"signed", b"unsigned", b"char", b"double", b"float", b"_Bool", b"void"}
_OTHER_SPECIFIERS = {b"const", b"volatile", b"static", b"extern", b"register", b"auto", b"inline", b"__inline",
                     b"__inline__", b"restrict", b"__restrict", b"__restrict__", b"typedef", b"__extension__",
                     b"_Thread_local", b"__thread", b"_Noreturn", b"__volatile__", b"__const"}
_SPECIFIERS = _BASIC | _OTHER_SPECIFIERS
_PRAGMA_VECTOR = re.compile(rb"^[ \t]*#[ \t]*pragma[ \t]+vector[ \t]*=[ \t]*([^\n]*?)[ \t]*$")
_LINE_MARKER = re.compile(rb'^[ \t]*#[ \t]*(?:line[ \t]+)?([0-9]+)[ \t]+"((?:\\.|[^"\\])*)"')


class TargetTypeError(ValueError):
    """Firmware source the pass cannot take; ``str()`` names the file and line."""


@dataclass(frozen=True)
class Isr:
    """An interrupt service routine found in a translation unit."""

    vector: int      #: IAR vector number (UART0RX_VECTOR = 18)
    function: str
    file: str
    line: int


def _tokens(text: bytes) -> list[tuple[str, bytes]]:
    return [(m.lastgroup or "punct", m.group()) for m in _TOKEN.finditer(text)]


def _retype(run: list[bytes]) -> list[bytes]:
    """The host spelling of one run of declaration-specifier keywords."""
    longs = run.count(b"long")
    if b"double" in run:
        return [b"float" if t == b"double" else t for t in run if t != b"long"]
    if longs == 1:
        out = [b"int" if t == b"long" else t for t in run if t != b"int"]
        return out
    if longs >= 2 or b"short" in run or b"char" in run:
        return run
    if b"int" in run:
        return [b"short" if t == b"int" else t for t in run]
    if b"signed" in run or b"unsigned" in run:
        out = []
        for t in run:
            out.append(t)
            if t in (b"signed", b"unsigned"):
                out.append(b"short")
        return out
    return run


def _vector_value(expr: bytes, where: str) -> int:
    """The number of a vector written as a name (``UART0RX_VECTOR``) or an integer
    expression (``(9 * 2u)``)."""
    # A macro from a system header brings line markers into the expansion: drop them.
    text = " ".join(ln for ln in expr.decode("ascii", "replace").splitlines() if not ln.lstrip().startswith("#"))
    text = text.strip()
    number = vector_number(text)
    if number is not None:
        return number
    plain = re.sub(r"(?<=[0-9a-fA-FxX])[uUlL]+\b", "", text)
    try:
        tree = ast.parse(plain, mode="eval")
    except SyntaxError:
        tree = None
    if tree is not None and all(isinstance(n, (ast.Expression, ast.BinOp, ast.Constant, ast.Add, ast.Mult, ast.Sub,
                                               ast.UnaryOp, ast.USub)) for n in ast.walk(tree)):
        value = eval(compile(tree, where, "eval"), {"__builtins__": {}})   # arithmetic on literals only
        if isinstance(value, int) and vector_number_valid(value):
            return value
    raise TargetTypeError(f"{where}: interrupt vector {text}: the MSP430F149 has no such vector; it has "
                          "PORT2_VECTOR, UART1TX_VECTOR, UART1RX_VECTOR, PORT1_VECTOR, TIMERA1_VECTOR, TIMERA0_VECTOR, "
                          "ADC12_VECTOR, UART0TX_VECTOR, UART0RX_VECTOR, WDT_VECTOR, COMPARATORA_VECTOR, "
                          "TIMERB1_VECTOR, TIMERB0_VECTOR, NMI_VECTOR (msp430x14x.h)")


def vector_number_valid(value: int) -> bool:
    """True for an F149 vector number (even, 2..30)."""
    return value % 2 == 0 and 2 <= value <= 30


def _next_function(tokens: list[tuple[str, bytes]], start: int) -> tuple[str, int] | None:
    """The first identifier followed by ``(`` from ``start`` (skipping attributes),
    with its index, before the declaration ends."""
    k, n = start, len(tokens)
    while k < n:
        kind, text = tokens[k]
        if kind == "punct" and text in (b";", b"{", b"}"):
            return None
        if kind == "ident" and text == b"__attribute__":
            k = _skip_parens(tokens, k + 1)
            continue
        if kind == "ident":
            j = k + 1
            while j < n and tokens[j][0] in ("space", "marker"):
                j += 1
            if j < n and tokens[j][1] == b"(":
                return text.decode(), k
        k += 1
    return None


def _skip_parens(tokens: list[tuple[str, bytes]], k: int) -> int:
    """Index after the balanced ``( ... )`` that starts at or after ``k``."""
    n, depth = len(tokens), 0
    while k < n and tokens[k][1] != b"(":
        k += 1
    while k < n:
        if tokens[k][1] == b"(":
            depth += 1
        elif tokens[k][1] == b")":
            depth -= 1
            if depth == 0:
                return k + 1
        k += 1
    return k


def rewrite(text: bytes, source: str) -> tuple[bytes, list[Isr]]:
    """Retype a preprocessed translation unit and find its ISRs.

    Parameters
    ----------
    text : bytes
        ``gcc -E`` output, with line markers.
    source : str
        The file it came from, for messages.

    Returns
    -------
    (bytes, list of Isr)
        The host translation unit, and the ISRs it declares (vector, function, file, line).
    """
    return _Rewriter(_tokens(text), source).run()


class _Rewriter:
    """One pass over a translation unit's tokens: each step takes the token at ``k``,
    appends what the host compiler gets to ``out`` and returns the next index, keeping
    the file and line that messages and ISRs name."""

    def __init__(self, tokens: list[tuple[str, bytes]], source: str):
        self.tokens = tokens
        self.out: list[bytes] = []
        self.isrs: list[Isr] = []
        self.file, self.line = source, 1
        self.pending_vectors: list[tuple[int, int]] = []   # from #pragma vector, waiting for a function

    def run(self) -> tuple[bytes, list[Isr]]:
        tokens, k, n = self.tokens, 0, len(self.tokens)
        while k < n:
            kind, tok = tokens[k]
            if kind == "marker":
                k = self._marker(k, tok)
                continue
            if kind == "space":
                self.line += tok.count(b"\n")
                self.out.append(tok)
                k += 1
                continue
            if self.pending_vectors and kind == "ident" and tok not in _SPECIFIERS:
                self._pragma_function(k)
            if kind == "ident" and tok == b"__attribute__":
                k = self._attribute(k)
            elif kind == "ident" and tok in _BASIC:
                k = self._type_run(k)
            else:
                self.out.append(tok)
                k += 1
        return b"".join(self.out), self.isrs

    def _marker(self, k: int, tok: bytes) -> int:
        """A line marker (where the text comes from) or a ``#pragma vector``."""
        marker = _LINE_MARKER.match(tok)
        pragma = _PRAGMA_VECTOR.match(tok)
        if marker:
            self.line, self.file = int(marker.group(1)) - 1, marker.group(2).decode("utf-8", "replace")
        elif pragma:
            for name in pragma.group(1).split(b","):
                self.pending_vectors.append((_vector_value(name, f"{self.file}:{self.line}"), self.line))
            self.out.append(b"")      # the pragma means nothing to the host compiler
            return k + 1
        self.out.append(tok)
        return k + 1

    def _pragma_function(self, k: int) -> None:
        """The function the pending ``#pragma vector`` lines belong to, if it starts at ``k``."""
        found = _next_function(self.tokens, k)
        if found is not None:
            for vector, pragma_line in self.pending_vectors:
                self.isrs.append(Isr(vector, found[0], self.file, pragma_line))
            self.pending_vectors = []

    def _attribute(self, k: int) -> int:
        """``__attribute__((...))``: an ``interrupt(X)`` one makes an ISR (and becomes
        ``used``, so that gcc keeps a function nothing calls); others pass through."""
        tokens = self.tokens
        end = _skip_parens(tokens, k + 1)
        body = b"".join(t for _, t in tokens[k:end])
        m = re.search(rb"\binterrupt\s*\((.*)\)\s*\)\s*\)\s*$", body, re.DOTALL)
        if m:
            vector = _vector_value(m.group(1), f"{self.file}:{self.line}")
            found = _next_function(tokens, end)
            if found is None:   # the attribute after the declarator: look back
                found = _previous_function(tokens, k)
            if found is None:
                raise TargetTypeError(f"{self.file}:{self.line}: interrupt attribute on something that is not a function")
            self.isrs.append(Isr(vector, found[0], self.file, self.line))
            self.out.append(b"__attribute__((used))")
        else:
            self.out.append(body)
        self.line += body.count(b"\n")
        return end

    def _type_run(self, k: int) -> int:
        """A run of type specifiers from ``k`` (spaces between): its basic types retyped to
        the target's widths, the run emitted with its spaces."""
        tokens, n = self.tokens, len(self.tokens)
        run: list[tuple[int, bytes]] = []
        j = k
        while j < n:
            jk, jt = tokens[j]
            if jk == "space":
                j += 1
                continue
            if jk == "ident" and jt in _SPECIFIERS:
                run.append((j, jt))
                j += 1
                continue
            break
        keywords = [t for _, t in run if t in _BASIC]
        host = _retype(keywords)
        if host != keywords:
            for idx, t in run:
                if t in _BASIC:
                    tokens[idx] = ("ident", b"")
            first_basic = next(idx for idx, t in run if t in _BASIC)
            tokens[first_basic] = ("ident", b" ".join(host))
        for idx in range(k, run[-1][0] + 1):
            t = tokens[idx][1]
            self.line += t.count(b"\n")
            self.out.append(t)
        return run[-1][0] + 1


def _previous_function(tokens: list[tuple[str, bytes]], k: int) -> tuple[str, int] | None:
    """The identifier before the parenthesised parameter list that ends just before ``k``."""
    j = k - 1
    while j >= 0 and tokens[j][0] in ("space", "marker"):
        j -= 1
    if j < 0 or tokens[j][1] != b")":
        return None
    depth = 0
    while j >= 0:
        if tokens[j][1] == b")":
            depth += 1
        elif tokens[j][1] == b"(":
            depth -= 1
            if depth == 0:
                break
        j -= 1
    j -= 1
    while j >= 0 and tokens[j][0] == "space":
        j -= 1
    if j >= 0 and tokens[j][0] == "ident":
        return tokens[j][1].decode(), j
    return None
