"""The safety pilot of thesis 7.3: the transmitter switch as PWM (:mod:`~hil.pilot.switch`),
the MSP430F2012 that turns it into a digital line (:mod:`~hil.pilot.f2012`), the pilot's
sticks into the FS-8 (:mod:`~hil.pilot.pilots`), and one run's session with its report
(:mod:`~hil.pilot.session`). docs/pilot-override.md states every assumption."""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from hil.pilot.session import PilotSession

#: The flight computer's pin the F2012's line is wired to (port, bit): P2.0, where the
#: ``override_isr`` build of the firmware listens (docs/pilot-override.md).
PILOT_PIN = (2, 0)


def involved(cfg) -> bool:
    """True when something in the configuration involves the F2012's line: override
    windows, switch glitches, or a build that listens to it (the listing's does not)."""
    return bool(cfg.pilot.override or cfg.faults.pilot_switch_glitch or cfg.firmware.override_isr)


def pilot_session(cfg, world) -> PilotSession | None:
    """The run's pilot, or None when nothing in the configuration involves the line (no
    new io lines then). A run without one imports nothing of this package but this
    module."""
    if not involved(cfg):
        return None
    from hil.compose import pilot_setup
    from hil.pilot.session import PilotSession
    return PilotSession(pilot_setup(cfg), math.radians(world.trim.theta_deg))
