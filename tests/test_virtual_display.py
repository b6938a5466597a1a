"""The private X display that pictures without a screen are made on."""

from __future__ import annotations

import ctypes
import ctypes.util
import shutil
from pathlib import Path

import pytest

from liggfoam.analysis import virtual_display

pytestmark = pytest.mark.skipif(shutil.which("Xvfb") is None or ctypes.util.find_library("X11") is None,
                                reason="Xvfb or libX11 not installed (make deps installs xvfb)")


def _xlib():
    xlib = ctypes.CDLL(ctypes.util.find_library("X11"))
    xlib.XOpenDisplay.restype = ctypes.c_void_p
    xlib.XOpenDisplay.argtypes = [ctypes.c_char_p]
    xlib.XCloseDisplay.argtypes = [ctypes.c_void_p]
    return xlib


def test_the_display_takes_one_connection_after_another():
    """pvbatch connects, closes and connects again; a server that resets
    when its last client leaves refuses some of those (one try in five or
    more, measured). 30 connections in a row must all be taken."""
    xlib = _xlib()
    with virtual_display.virtual_display() as display:
        taken = []
        for _ in range(30):
            connection = xlib.XOpenDisplay(display.encode())
            taken.append(bool(connection))
            if connection:
                xlib.XCloseDisplay(connection)
    assert all(taken), f"{taken.count(False)} of 30 connections to {display} refused"


def test_the_server_is_gone_after_the_block():
    """Its socket is removed before the next render starts, so nothing meets
    a server that is still closing."""
    with virtual_display.virtual_display() as display:
        socket = Path("/tmp/.X11-unix") / f"X{display.lstrip(':')}"
        assert socket.exists()
    assert not socket.exists()
    assert _xlib().XOpenDisplay(display.encode()) is None
