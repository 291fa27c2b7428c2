"""The safety pilot of thesis 7.3: the transmitter switch as PWM (:mod:`~hil.pilot.switch`),
the MSP430F2012 that turns it into a digital line (:mod:`~hil.pilot.f2012`), the pilot's
sticks into the FS-8 (:mod:`~hil.pilot.pilots`), and one run's session with its report
(:mod:`~hil.pilot.session`). docs/pilot-override.md states every assumption. The run's
session is built from the configuration by :func:`hil.compose.pilot_session`."""
from __future__ import annotations

#: The flight computer's pin the F2012's line is wired to (port, bit): P2.0, where the
#: ``override_isr`` build of the firmware listens (docs/pilot-override.md).
PILOT_PIN = (2, 0)
