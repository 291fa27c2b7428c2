"""The closed loop of thesis chapter 7.4, driven by one clock counted in ACLK ticks.

At each physics step boundary (10 ms by default) the loop

1. starts a GPS epoch on each whole second: the epoch's faults are set and the receiver
   model turns truth into Garmin sentences, whose bytes get arrival ticks at the uart0
   baud rate;
2. hands the board what is due at the boundary: the uart0 bytes that have arrived, in
   runs ending at a ``*``, and every ``1/ir.update_hz`` s the analog voltages (``V``);
3. logs a states.csv row every ``1/output.states_rate_hz`` s;
4. integrates the airframe, several steps in one call when nothing is due between;
5. after the run that completes a fix, reads the board's answer: DAC7512 frames (new
   commands, in effect from the next step), telemetry bytes, findings.

How time reaches the board is its pacing's business (:mod:`hil.loop.pacing`):
``LockStep`` moves the board's clock with ``T`` lines and waits on ``S`` barriers
(through the board exchange, the only owner of both), so nothing depends on the wall
clock; ``RealTime`` sleeps to the end of each step and measures how late it was.
docs/bench.md tells the whole story.
"""
from __future__ import annotations

import math
import time

import numpy as np

from hil.boards import BoardFailure, BoardHandle, Collected
from hil.compose import (envelope_limits, gps_source, loop_params, pilot_session, recorder_params, steps,
                          waypoint_monitor)
from hil.earth import LocalFrame
from hil.envelope import EnvelopeMonitor
from hil.link import LinkError
from hil.link import io_protocol as iop
from hil.loop.analog import AnalogSource
from hil.loop.epochs import EpochSource
from hil.loop.gps import GpsSource
from hil.loop.pacing import LockStep, RealTime
from hil.loop.params import LoopParams
from hil.loop.pilot import PilotSource
from hil.loop.recorder import EpochRecorder, EpochRows, EpochState, StatesLog
from hil.loop.schedule import Schedule, Source, Stop
from hil.loop.states import StatesSource
from hil.loop.uart import UartSource
from hil.report.summary import FlightResult, build_summary
from hil.report.writer import EpochRow
from hil.sensors.gps import ACLK_HZ
from hil.world import World

__all__ = ["Bench", "EpochState", "TelemetryCommands"]


# -- the loop -----------------------------------------------------------------------------------

class Bench:
    """One run of the bench.

    Parameters
    ----------
    cfg : hil.config.BenchConfig
    board : hil.boards.BoardHandle
        Already started; lock-step or real time as it says.
    writer : hil.report.writer.RunWriter
    faults : hil.faults.FaultPlan or None
    progress : callable or None
        Called with (epochs_done, n_epochs) after each epoch.
    clock : object with ``monotonic()`` and ``sleep(s)``
        Wall clock for pacing a real-time board (default: the ``time`` module); never
        consulted for a lock-step board except to report wall_seconds.
    """

    def __init__(self, cfg, board: BoardHandle, writer, faults=None, progress=None, clock=time,
                 startup_seconds: float | None = None):
        self.board, self.writer = board, writer
        self.clock = clock
        if faults is None:
            from hil.faults import FaultPlan
            faults = FaultPlan.none()
        self.faults = faults
        self.progress = progress
        # The types imported at the top, not only inside hil.compose: a sweep imports
        # hil.bench before it forks its workers (hil.sweep.task.preload).
        p: LoopParams = loop_params(cfg)
        self.params = p
        self.steps = steps(cfg)
        self.world = World(cfg, rng=np.random.default_rng([p.seed, 201]), n_steps=self.steps.total)
        frame = LocalFrame(p.origin_deg[0], p.origin_deg[1], 0.0)
        self.gps: GpsSource = gps_source(cfg, frame, faults)
        # The safety pilot of thesis 7.3 (hil/pilot): None unless the run involves it.
        pilot = pilot_session(cfg, math.radians(self.world.trim.theta_deg))
        has_io = board.io is not None
        rows = EpochRows(self.world, waypoint_monitor(cfg), pilot, has_io, p.dac_v, p.h_d_m)
        # The ground and the airframe model's validity envelope (hil/envelope.py).
        self.recorder = EpochRecorder(recorder_params(cfg), writer, rows, StatesLog(self.world, frame, writer, p.dac_v),
                                      EnvelopeMonitor(envelope_limits(cfg)), clock)
        self.recorder.startup_seconds = startup_seconds
        # Without an io link the loop closes through the telemetry record's commands.
        by_telemetry = p.command_source == "telemetry" or (p.command_source == "auto" and not has_io)
        self.commands = TelemetryCommands(self.world, *p.dac_v) if by_telemetry else None
        self.epochs = EpochSource(self.steps.steps_per_s, self.recorder, faults, self.world, self.interim_summary,
                                  p.silent_limit, self._epoch_done)
        self.pacing: LockStep | RealTime | None = None
        self.sim_ticks = 0
        self.error: str | None = None

    def _epoch_done(self, epochs_done: int) -> None:
        if self.progress is not None:
            self.progress(epochs_done, self.n_epochs)

    # What the runner and hooks called after each epoch read (hil/groundstation/session.py).
    @property
    def n_epochs(self) -> int:
        return self.steps.n_epochs

    @property
    def epochs_done(self) -> int:
        return self.recorder.epochs_done

    @property
    def last_epoch_row(self) -> EpochRow | None:
        """The row of the last epoch ended; earlier rows are in epochs.csv only."""
        return self.recorder.last_epoch_row

    @property
    def findings(self) -> list[dict]:
        return self.recorder.findings.entries

    @property
    def fix_truth(self) -> dict[str, float]:
        """Truth at the last fix beyond the epoch row (heading, airspeed, body rates, velocity)."""
        return self.recorder.rows.fix_truth

    def boundary_tick(self, k: int) -> int:
        """ACLK tick of physics step boundary ``k`` (:meth:`hil.loop.schedule.StepClock.tick`)."""
        return self.steps.clock.tick(k)

    def sources(self, pacing) -> list[Source]:
        """The run's host sources, in the order they act at a boundary (each says when it
        is next due and what it does then: hil/loop/)."""
        steps, world = self.steps, self.world
        uart = UartSource(pacing, steps.clock, self.faults.wire, self.writer)
        self.gps.attach(world, self.writer, self.recorder, pacing)
        out: list[Source] = [self.epochs, self.gps]
        pilot = self.recorder.rows.pilot      # the session, whose figures the epoch rows show
        if pilot is not None:
            out.append(PilotSource(pilot, world, uart, steps.clock))
        out += [uart, AnalogSource(steps.v_period, world)]
        if self.faults.resets is not None:
            out.append(self.faults.resets)
        out.append(StatesSource(steps.state_period, self.recorder.states))
        return out

    def run(self) -> FlightResult:
        """Fly the scenario; returns what it produced (the summary is also written to
        summary.json)."""
        board, writer = self.board, self.writer
        wall_start = self.clock.monotonic()
        baud = self.params.baud
        pacing = self.pacing = (LockStep(board, baud, write_ahead=not self.faults.alters_rx) if board.lockstep
                                else RealTime(board, baud, self.clock, wall_start))
        total, dt_s = self.steps.total, 1.0 / self.steps.steps_per_s
        sources = self.sources(pacing)
        schedule = Schedule(total, sources)
        # Stepping several physics steps in one call is exact only while nothing in
        # between needs the host: a lock-step board, no per-step wind or GPS history.
        batch = pacing.batch and self.faults.wind is None and not self.gps.observes
        writer.begin_track(self.params.start_utc, self.recorder.waypoints()[1],
                           self.params.track_name or writer.run_dir.name)
        try:
            self.faults.begin_epoch(0.0, self.world)
            boot_lines = [line for source in sources for line in source.boot_lines()]
            if boot_lines:
                pacing.send(boot_lines, urgent=False)
            got = pacing.boot(self.world.adc_voltages(), self.params.boot_s)
            if got is not None:
                self.absorb(got)
            k = 0
            while k < total:
                sync = self._stop(schedule, k)                         # fire what is due
                # Nothing is due before ``end`` but the passive ``stops``; a step whose
                # barrier is awaited ends at the next boundary (its answer acts there).
                end, stops = schedule.stretch(k) if batch and sync is None else (k + 1, [])
                k, crashed = self._fly(schedule, k, end, stops)       # integrate
                got = pacing.answer(sync, self._flush_logs, k * dt_s)  # the board's answer
                if got is not None:
                    # Commands from this barrier act from the next boundary on. While
                    # the board works on it, the last epoch's logs are written.
                    self.absorb(got)
                if crashed:
                    break           # into the ground: nothing after it is a flight
            self.sim_ticks = writer.io_tick = self.boundary_tick(min(k, total))
            self.absorb(pacing.finish(self.sim_ticks))
            if self.recorder.epoch is not None:
                self.epochs.end()
        except (BoardFailure, LinkError) as exc:
            self.error = self._failure(exc)
            raise
        except BaseException:
            self.error = f"t = {self.sim_ticks / ACLK_HZ:.2f} s: interrupted"
            raise
        finally:
            self.recorder.wall_seconds = self.clock.monotonic() - wall_start
            self.recorder.states.flush()
            writer.flush()
            writer.write_summary(self.summary(complete=self.error is None))
        return self.result(complete=True)

    def _stop(self, schedule: Schedule, k: int, passive_only: bool = False) -> int | None:
        """At boundary ``k``, fire what is due (``passive_only``: a passive stop of
        :meth:`Schedule.stretch`). Returns the barrier to wait for after the step, or None."""
        b = self.sim_ticks = self.writer.io_tick = self.steps.clock.tick(k)
        return schedule.fire(Stop(k, b, k / self.steps.steps_per_s, self.pacing, self._announce), passive_only)

    def _announce(self, name: str) -> None:
        """A fault names itself in the epoch's ``faults`` column as it acts."""
        if self.recorder.epoch is not None:
            self.recorder.epoch.faults.append(name)

    # -- 3. the logs ------------------------------------------------------------------------------
    def _flush_logs(self) -> None:
        """The logs of the epoch so far, while the board works (hil/loop/recorder.py)."""
        self.recorder.flush_logs(self.interim_summary)

    def interim_summary(self) -> dict:
        """summary.json while the run flies: a run killed now leaves it, so it says so."""
        return {**self.summary(complete=False), "error": INTERIM_ERROR}

    # -- 4. the airframe ---------------------------------------------------------------------------
    def _fly(self, schedule: Schedule, k: int, end: int, stops: list[int]) -> tuple[int, bool]:
        """Integrate from boundary ``k`` to ``end``, stopping at the passive ``stops`` on
        the way; returns the boundary reached (``end``, or the one where the aircraft
        reached the ground) and whether it did.

        One kernel call gives the state at each stop, where what is due is then done,
        and the envelope checked, as if each stretch had been a call of its own (same
        bits, same lines, same ticks, same order)."""
        dt_s = 1.0 / self.steps.steps_per_s
        if not stops:
            return end, self._integrate(k * dt_s, end, end - k)
        stops = [*stops, end]
        world = self.world
        start = world.state, world.controls, world.copilot.loop_state
        ends = world.step_stretches(dt_s, [j - i for i, j in zip([k, *stops], stops)])
        last = world.state, world.controls
        for j, (state, controls) in zip(stops, ends):
            world.state, world.controls = state, controls
            if self._reached_ground(j):
                if j < end:
                    # Back to the start and on to the ground only, as if the flight had
                    # been integrated stretch by stretch.
                    world.state, world.controls, world.copilot.loop_state = start
                    world.step(dt_s, j - k)
                return j, True
            if j == end:
                break
            sync = self._stop(schedule, j, passive_only=True)     # only passive sources are due here
            assert sync is None, "a passive stop set a barrier to await"
        world.state, world.controls = last
        return end, False

    def _integrate(self, t_s: float, k_end: int, n: int) -> bool:
        """``n`` physics steps from ``t_s`` to step ``k_end``, with the DAC outputs held;
        True when the aircraft has reached the ground (the envelope is checked at the end
        of every such stretch, at least every analog update)."""
        world = self.world
        if self.faults.wind is not None:
            world.wind_ned_mps = self.faults.wind.wind(t_s)
        world.step(1.0 / self.steps.steps_per_s, n)
        return self._reached_ground(k_end)

    def _reached_ground(self, k_end: int) -> bool:
        """Check the envelope at the end of a stretch (at step ``k_end``); True when the
        aircraft has reached the ground. Feeds a receiver with latency its history."""
        world = self.world
        dt_s = 1.0 / self.steps.steps_per_s
        out = world.outputs()
        crashed = self.recorder.envelope.check(k_end * dt_s, world.alt_msl_m(), out.alpha_rad, out.beta_rad, out.airspeed_mps)
        if self.gps.observes:
            self.gps.observe(k_end * dt_s, world)
        return crashed

    def _failure(self, exc: BoardFailure | LinkError) -> str:
        """The run's error for a board or link failure: when, what, and how the board
        process ended and what it last wrote, where known."""
        board = self.board
        error = f"t = {self.sim_ticks / ACLK_HZ:.2f} s: {exc}"
        if isinstance(exc, LinkError):
            # A closed pty often is the first sign of a dead board process: say which.
            self._settle_exit()
            how = board.exit_status()
            if how is not None:
                error += f" (the board process {how})"
        tail = board.stderr_tail()
        if tail:
            error += "\nboard stderr (last lines):\n" + tail
        return error

    def _settle_exit(self) -> None:
        """Give a board process whose links just closed a moment to be reaped."""
        proc = getattr(self.board, "proc", None)
        if proc is not None:
            try:
                proc.wait(timeout=1.0)
            except Exception:
                pass

    # -- 5. what came back ------------------------------------------------------------------------
    def absorb(self, got: Collected) -> None:
        """Act on what the board sent: DAC frames, findings, telemetry bytes."""
        dac = self.world.dac
        t_s = self.sim_ticks / ACLK_HZ
        for line in got.lines:
            kind = line[:2]
            try:
                # The board's commands, D pp hh and P pp, straight from the bytes.
                if kind == b"D " and len(line) == 7 and line[4] == 0x20:
                    dac.feed_spi(int(line[2:4], 16), int(line[5:7], 16))
                    continue
                if kind == b"P " and len(line) == 4:
                    dac.feed_p5(int(line[2:4], 16))
                    continue
            except ValueError:
                pass
            msg = iop.parse_board_line(line.decode("ascii", "replace"))
            if isinstance(msg, iop.SpiByte):
                dac.feed_spi(msg.p5out, msg.byte)
            elif isinstance(msg, iop.PortChange):
                dac.feed_p5(msg.p5out)
            elif isinstance(msg, iop.BoardFinding):
                self.recorder.findings.add(t_s, msg.text)
            elif isinstance(msg, iop.BoardError):
                raise BoardFailure(f"the board rejected a host line: {msg.text}")
        if got.tx0:
            data = got.tx0 if self.faults.wire is None else self.faults.wire.from_board(t_s, got.tx0)
            self.writer.uart0_tx(data)
            for rec in self.recorder.downlink.feed(t_s, data):
                if self.commands is not None:
                    self.commands.apply(rec)

    # -- the result ----------------------------------------------------------------------------
    def result(self, complete: bool) -> FlightResult:
        """What the flight has produced so far (``complete``: it reached its end)."""
        board = self.board
        return self.recorder.result(
            complete, error=self.error,
            board={"kind": self.params.board_kind, "lockstep": board.lockstep,
                   "command_source": "dac" if self.commands is None else "telemetry", "pid": board.pid},
            sim_ticks=self.sim_ticks, faults_injected=self.faults.injected,
            lateness_s=self.pacing.lateness_s if self.pacing is not None else (),
            capture=self.gps.capture.summary() if self.gps.capture is not None else None)

    def summary(self, complete: bool) -> dict:
        """summary.json of the flight so far."""
        return build_summary(self.result(complete), self.params.criteria)


#: The error of a summary written while the run flies (replaced when the run ends).
INTERIM_ERROR = ("incomplete: written while the run was still flying; a run that ends replaces this summary, "
                 "so a run killed (SIGKILL, power loss) leaves it")


class TelemetryCommands:
    """The loop closed through the telemetry record's pitch and roll commands (a board
    without an io link): each record's angles become the four DAC voltages the
    firmware's actuate functions would have written.

    Parameters
    ----------
    world : hil.world.World
    vmax_v, voffset_v : float
        The firmware's actuate constants (V).
    """

    def __init__(self, world, vmax_v: float, voffset_v: float):
        self.world, self.span_v = world, vmax_v - voffset_v

    def _split(self, angle_deg) -> tuple[float, float]:
        if angle_deg is None or not math.isfinite(angle_deg):
            return 0.0, 0.0
        v = self.span_v * math.sin(math.radians(angle_deg))
        return (v, 0.0) if v >= 0 else (0.0, -v)

    def apply(self, rec) -> None:
        pp, pm = self._split(rec.pitch_cmd_deg)
        bp, bm = self._split(rec.roll_cmd_deg)
        self.world.dac_override_v = (pp, bp, pm, bm)
