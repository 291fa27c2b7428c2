"""Fixtures of the native-board tests: the firmwares of tests/native/firmwares, built
once per session into a cache of the session's own."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

FIRMWARES = Path(__file__).parent / "firmwares"

needs_gcc = pytest.mark.skipif(shutil.which("gcc") is None, reason="the native board needs gcc")


@pytest.fixture(scope="session")
def native_cache(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("native-cache")


@pytest.fixture(scope="session")
def build_firmware(native_cache):
    """``build_firmware("uart_echo", opt="O0", sanitize=False, ...)`` -> a NativeBuild."""
    from firmware_model.native.cbuild import BuildOptions, build
    built: dict = {}

    def make(*names: str, **options):
        key = (names, tuple(sorted(options.items())))
        if key not in built:
            sources = tuple(str(FIRMWARES / f"{n}.c") for n in names)
            built[key] = build(BuildOptions(sources, **options), cache_dir=native_cache)
        return built[key]
    return make


@pytest.fixture
def native_board(build_firmware):
    """``native_board("uart_echo", **build options)`` -> a powered NativeBoard."""
    from firmware_model.native.board import NativeBoard

    def make(*names: str, **options):
        board = NativeBoard(build_firmware(*names, **options).directory)
        board.power_on()
        return board
    return make


def tx(events) -> bytes:
    """The UART0 bytes among a board's events."""
    return bytes(e[1] for e in events if e[0] == "TX0")
