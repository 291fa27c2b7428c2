"""The thesis's design in float64: chapter 5 guidance and chapter 6 autopilots.

The bench's emulated board runs the Appendix C firmware as it was written for the
MSP430 (float32, fixed parse offsets, its quirks). This package is the other half of
the picture: the design the firmware was written from, straight from the thesis's
equations, for back-to-back runs (``board.kind = "model"``, ``hil compare``) and for
the chapter 6 simulation experiments (``hil design``).

Modules
-------
guidance        vector-field path following, eqs. 5.1-5.6
autopilot_pi    P heading hold and PI altitude hold, eqs. 6.26-6.29
autopilot_fl    feedback-linearization laws, eqs. 6.1-6.14
estimation      angle of attack from the climb rate (eq. 6.16), high-gain observer
                (eqs. 6.17-6.25)
aero            the lift and drag the design assumes known (Appendix B)
measurements    what the design sees: parsed NMEA, the IR and pitot voltages inverted,
                or the true state
computer        one fix of the design: guidance, estimators, autopilot
actuation       the DAC7512 words actuatePitch/actuateBank write for a command
downlink        the 98-byte telemetry record the firmware sends
board           the design as a board behind the bench's board handle (io protocol in
                memory)
experiments     the chapter 6 figures in the 6-DOF world (``experiment_plots`` draws
                them, ``cli`` is ``hil design``)
claims          what the thesis says of each figure, checked against the experiment

Nothing here imports ``firmware_model``: the design knows the firmware only through
the thesis and the bytes on the links.
"""
