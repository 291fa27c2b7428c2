"""Serial links between host and board, chosen by URL like pyserial does.

``pty:``            a fresh pty pair (the board is told the slave path)
``/dev/ttyUSB0``    a real port
``loop://``, ``spy://...``, ``socket://...``  any pyserial URL
"""
from hil.link.base import Link, LinkClosed, LinkError, read_sending
from hil.link.memory import MemoryLink
from hil.link.pty_link import PtyLink
from hil.link.serial_link import STANDARD_BAUD_RATES, SerialLink


def open_link(url: str, baud: int = 9600, name: str = "link") -> Link:
    """Open a link by URL or device path.

    Parameters
    ----------
    url : str
        ``pty:`` for a new pty pair, otherwise a device path or pyserial URL.
    baud : int
        Line rate in bit/s (ignored by ptys and ``loop://``).
    name : str
        What error messages call the link (``uart0``, ``io``).
    """
    if url == "pty:":
        return PtyLink(name)
    return SerialLink(url, baud, name)


__all__ = ["Link", "LinkClosed", "LinkError", "MemoryLink", "PtyLink", "SerialLink",
           "STANDARD_BAUD_RATES", "open_link", "read_sending"]
