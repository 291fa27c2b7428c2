"""The native board: a user's C firmware, built by cbuild.py, behind the emulated
board's interface (firmware_model/board.py), so that the same io server runs it.

The library is loaded with ctypes; its runtime holds the CPU, the peripherals and the
firmware's memory. One library is one board: a power-on restores its statics.
"""
from __future__ import annotations

import ctypes
import json
import os
import shutil
from pathlib import Path

from firmware_model.board import check_pin, check_voltages
from firmware_model.native.cbuild import LIBRARY, load_build
from firmware_model.native.shim import ALIASES, REGISTERS, VECTORS, vector_name

#: Blocks main may run in one pass before it is stopped (a barrier; a firmware whose
#: main is never idle costs this much per barrier).
MAIN_BUDGET_BLOCKS = 1_000_000
#: Blocks one interrupt may run before it counts as never returning.
ISR_BUDGET_BLOCKS = 20_000_000
#: Interrupts in a row (with no return to main) after which a flag that is never
#: cleared counts as a hang (the emulated board's port limit is 64; a UART TX
#: interrupt legitimately runs once per byte of a record).
MAX_ISR_RUNS = 100_000

_EV_TX0, _EV_SPI, _EV_P5, _EV_FINDING = 1, 2, 3, 4
_REGISTERS = {r.name: r for r in REGISTERS}
_REGISTERS.update({alias: _REGISTERS[name] for alias, name in ALIASES.items()})
_STOPS = {0: "running", 1: "idle", 2: "budget", 3: "lpm", 4: "hung", 5: "returned"}


class NativeFinding(str):
    """An ``E`` line's text from the native runtime (already in io-protocol form)."""


class NativeBoard:
    """The firmware of a native build directory, as a :class:`firmware_model.board.Board`.

    Parameters
    ----------
    directory : path
        A build directory (``firmware-model native build`` prints it).
    """

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)
        self.meta = load_build(self.directory)
        self.name = self.meta["name"]
        lib = self.lib = ctypes.CDLL(str(self.directory / LIBRARY))
        lib.hil_rx.argtypes = (ctypes.c_char_p, ctypes.c_size_t)
        lib.hil_advance.argtypes = (ctypes.c_uint64,)
        lib.hil_aclk_ticks.restype = ctypes.c_uint64
        lib.hil_blocks.restype = ctypes.c_uint64
        lib.hil_events.restype = ctypes.c_void_p
        lib.hil_events.argtypes = (ctypes.POINTER(ctypes.c_size_t),)
        lib.hil_configure.argtypes = (ctypes.c_uint64, ctypes.c_uint64, ctypes.c_uint64)
        lib.hil_proxy.argtypes = (ctypes.c_int, ctypes.POINTER(ctypes.c_uint64))
        lib.hil_vector_isr.restype = ctypes.c_char_p
        lib.hil_set_analog.argtypes = (ctypes.c_double,) * 4
        lib.hil_set_digital.argtypes = (ctypes.c_int,) * 3
        lib.hil_reg_write.argtypes = (ctypes.c_uint, ctypes.c_uint, ctypes.c_uint)
        lib.hil_reg_read.argtypes = (ctypes.c_uint, ctypes.c_uint)
        lib.hil_reg_read.restype = ctypes.c_uint
        lib.hil_configure(MAIN_BUDGET_BLOCKS, ISR_BUDGET_BLOCKS, MAX_ISR_RUNS)
        lib.hil_proxy_reset()       # a library loaded before in this process: a new board all the same
        self._load_symbols()
        self._length = ctypes.c_size_t()
        self._events: list = []
        self.last_stop = "running"

    def _load_symbols(self) -> None:
        rows = []
        for line in (self.directory / "symbols.txt").read_text().splitlines():
            parts = line.split()
            if len(parts) == 3 and parts[0].isdigit():
                # The runtime's functions are in the table without a name: an address in
                # one of them is not in the firmware.
                rows.append((int(parts[0]), parts[1].encode() if parts[2] == "fw" else None))
        self._sym_offsets = (ctypes.c_uint64 * len(rows))(*(o for o, _ in rows))
        self._sym_names = (ctypes.c_char_p * len(rows))(*(n for _, n in rows))
        self.lib.hil_set_symbols(self._sym_offsets, self._sym_names, ctypes.c_size_t(len(rows)))

    # ---- the Board interface ---------------------------------------------------------------
    @property
    def aclk_ticks(self) -> int:
        return int(self.lib.hil_aclk_ticks())

    @property
    def hung(self) -> bool:
        return bool(self.lib.hil_hung())

    def power_on(self) -> None:
        """Reset (registers to PUC values, statics as loaded) and run main until it parks."""
        self.last_stop = _STOPS.get(self.lib.hil_power_on(), "?")

    def rx(self, data: bytes) -> None:
        """Bytes on UART0 RX, each a request the CPU takes as its enables allow."""
        if data:
            self.lib.hil_rx(bytes(data), len(data))

    def advance(self, aclk_ticks: int) -> None:
        """Let ``aclk_ticks`` ACLK ticks pass (Timer A, ADC12, their interrupts)."""
        if isinstance(aclk_ticks, bool) or not isinstance(aclk_ticks, int) or aclk_ticks < 0:
            raise ValueError(f"aclk_ticks: expected a non-negative int, got {aclk_ticks!r}")
        self.lib.hil_advance(aclk_ticks)

    def main_pass(self) -> None:
        """Run main until it is idle, in a low-power mode or out of its block budget."""
        self.last_stop = _STOPS.get(self.lib.hil_main_pass(), "?")

    def set_analog_inputs(self, a0_v: float, a1_v: float, a2_v: float, a3_v: float) -> None:
        """Voltages on A0..A3 (V), held until changed."""
        self.lib.hil_set_analog(*check_voltages((a0_v, a1_v, a2_v, a3_v)))

    def set_digital_input(self, port: int, bit: int, level: int) -> None:
        """Drive pin P``port``.``bit`` to ``level``; an enabled port interrupt runs at once."""
        check_pin(port, bit, level)
        self.lib.hil_set_digital(port, bit, level)

    def take_events(self) -> list:
        """Drain the observable events, in order: ("TX0", b), ("SPI", p5out, b), ("P5", v),
        ("FINDING", text)."""
        address = self.lib.hil_events(ctypes.byref(self._length))
        n = self._length.value
        if not n:
            return []
        raw = ctypes.string_at(address, n)
        self.lib.hil_events_clear()
        events: list = []
        k = 0
        while k < n:
            kind = raw[k]
            if kind == _EV_TX0:
                events.append(("TX0", raw[k + 1]))
                k += 2
            elif kind == _EV_SPI:
                events.append(("SPI", raw[k + 1], raw[k + 2]))
                k += 3
            elif kind == _EV_P5:
                events.append(("P5", raw[k + 1]))
                k += 2
            else:
                length = raw[k + 1] | raw[k + 2] << 8
                events.append(("FINDING", NativeFinding(raw[k + 3:k + 3 + length].decode("utf-8", "replace"))))
                k += 3 + length
        return events

    # ---- registers, for tests and tools ------------------------------------------------------
    def read_register(self, name: str) -> int:
        """A register by its msp430x14x.h name, read as the firmware would (with its effects)."""
        reg = _REGISTERS[name]
        return int(self.lib.hil_reg_read(reg.address, reg.width // 8))

    def write_register(self, name: str, value: int) -> None:
        """A register by name, written as the firmware would (its effects follow)."""
        reg = _REGISTERS[name]
        self.lib.hil_reg_write(reg.address, reg.width // 8, value)

    @property
    def timer_out1(self) -> int:
        """Timer A's OUT1 level (the ADC12's trigger)."""
        return int(self.lib.hil_timer_out1())

    # ---- what the run tells about the firmware -----------------------------------------------
    def timing_proxy(self) -> dict:
        """Blocks per main pass and per ISR run: runs, worst, median and mean (blocks are
        not cycles: docs/native-board.md, "Timing")."""
        out = (ctypes.c_uint64 * 4)()

        def entry(vector: int) -> dict:
            self.lib.hil_proxy(vector, out)
            runs, total, worst, median = (int(x) for x in out)
            return {"runs": runs, "worst_blocks": worst, "median_blocks": median,
                    "mean_blocks": round(total / runs, 1) if runs else 0.0}

        isrs = {}
        for name, number in VECTORS.items():
            isr = self.lib.hil_vector_isr(number)
            if isr:
                isrs[isr.decode().split(":")[0]] = {"vector": vector_name(number), **entry(number)}
        return {"main": entry(-1), "isrs": isrs, "blocks_total": int(self.lib.hil_blocks())}

    def reset_stats(self) -> None:
        """Start the timing proxy again (a new board for another run: io ``N``)."""
        self.lib.hil_proxy_reset()

    def coverage_to(self, directory: str | Path) -> None:
        """Send the gcov data of a coverage build to ``directory`` (its notes copied there
        now, its counters written there when the board stops)."""
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        for note in self.directory.glob("*.gcno"):
            shutil.copy(note, out / note.name)
        # gcov writes GCOV_PREFIX + the object's path less its first GCOV_PREFIX_STRIP parts.
        os.environ["GCOV_PREFIX"] = str(out.resolve())
        os.environ["GCOV_PREFIX_STRIP"] = str(len(Path(self.meta["object_dir"]).parts) - 1)

    def dump_coverage(self) -> None:
        """Write the gcov counters now (a coverage build; at exit gcov writes them too)."""
        dump = getattr(self.lib, "__gcov_dump", None)
        if dump is not None:
            dump()

    def write_stats(self, path: str | Path) -> None:
        """The build and the timing proxy as JSON, for the run directory."""
        stats = {"board": "native", "build": self.name, "key": self.meta["key"], "directory": str(self.directory),
                 "options": self.meta["options"], "isrs": self.meta["isrs"],
                 "timing_proxy": self.timing_proxy()}
        Path(path).write_text(json.dumps(stats, indent=2) + "\n")
