"""`RemoteServoAxis`: a `ServoAxis` whose servo loop and plant run in a networked drive (the
plant server, docs/hil.md) instead of the in-process kernel.

Everything the ladder sees is inherited unchanged: the planner, motion instructions
(`execute_*`), their timed effects (`_at` / `_set_mode` / `write_gain`) and the AXIS attribute
list. Only the kernel-advancing part differs: `advance(t_ns)` applies the queued effects to the
local state vector, then *publishes* a command snapshot (mode, direct volts, the planner's
position / velocity at t, gains, fault-reset count) and *takes* the drive's latest status
(positions, error, output, state) into the same state slots the attribute getters read.

Link status as a Logix module's connection: the drive is a device of its own (the I/O map's
device name, or `<axis>_drive` for an axis's `drive:` key) with status points
`<device>.Connected`, `.FaultCode` (the link code below, 0 when up), `.ErrorCount`,
`.LastUpdate` (ms) and GSV `MODULE <device>` (EntryStatus, FaultCode, ErrorCount, LastUpdate,
Connected, Session). The link is up once the drive has *applied* this controller's commands
(three exchanges in a row name its session the owner and acknowledge one of its last sequence
numbers): then it owns the drive and the drive has reset its plant. `links()` /
`link_events()` give the same to the console and to `Controller.wait_links` (`softplc run`
waits for it before the first scan).

The bus exchange runs in a thread of its own, every `rpi_ms`, through a transport
(`drive/transports.py`): Modbus TCP - one FC 23 request (write holding registers 0..27, read the
status mirror 100..129; `drive/modbus_map.py`) with `timeout_ms`; or CAN - python-can
`socketcand` client, Command / Control / Gain frames sent, the drive's cyclic status frames
received in between (`drive/can_frames.py`). The scan
never waits on it: the two sides swap immutable tuples. A lost or refused connection, an answer
(Modbus) or a status frame (CAN) later than `timeout_ms`, faults the axis (AxisState 3, AxisFault bit 3 = 8, motion in
process ended) and the thread reconnects with a doubling backoff; MAFR resets the fault once the
link is up again. The drive's own watchdog puts the valve at 0 V if the controller goes silent.

Project file, per axis:

    axes:
      Axis1:
        drive: {modbus: 127.0.0.1:5021, rpi_ms: 2, timeout_ms: 20}
        # or: drive: {can: socketcand:127.0.0.1:29536:can0, node_id: 1, rpi_ms: 2, timeout_ms: 20}

or, leaving the project as it is, an I/O map's `role: drive` device (io/hil_modbus.yaml):

    devices:
      drive1: {role: drive, axis: Axis1, modbus: 127.0.0.1:5021, rpi_ms: 2, timeout_ms: 200}

`--trace` rows: see `_record`.
"""

from __future__ import annotations

import math
import secrets
import sys
import threading
import time
from collections import deque
from dataclasses import dataclass

from softplc.core.datatypes import BOOL, DINT
from softplc.core.links import LinkEvent, LinkStatus
from softplc.core.system_objects import Attribute
from softplc.drive import modbus_map as R
from softplc.drive.settings import DriveConfig
from softplc.drive.transports import (
    LINK_CONNECT,
    LINK_OK,
    LinkDown,
    describe_link,
    open_transport,
)
from softplc.fieldbus.device import (
    DINT_MAX,
    ENTRY_CONNECTING,
    ENTRY_FAULTED,
    ENTRY_RUNNING,
    STATUS_POINTS,
)
from softplc.motion import axis_vectors as L
from softplc.motion.axis import (
    AXIS_FAULTED,
    ERR_AXIS_FAULTED,
    FAULT_BIT_CONNECTION,
    SERVO_CONTROL,
    AxisConfig,
    MotionControl,
    ServoAxis,
)
from softplc.plant.params import PlantParams
from softplc.plant.vectors import DX, P1, P2, X

ACKS_TO_CONNECT = 3  # exchanges in a row whose status names us the owner and acknowledges one of our last ACK_WINDOW sequences
ACK_WINDOW = 8
ACK_WAIT = "waiting for the drive to apply this controller's commands"
MAX_EVENTS = 10_000


@dataclass(frozen=True)
class Link:
    up: bool
    code: int
    status: dict | None
    wall_ns: int
    rtt_ns: int = 0
    why: str = ""


class RemoteServoAxis(ServoAxis):
    advance_before_output_scan = True  # the scan's writes go to the drive as its outputs are written
    runs_tuning_move = False  # MRAT: the drive runs no tuning move (TuneStatus 8)

    def __init__(self, config: AxisConfig, plant: PlantParams, drive: DriveConfig | None = None):
        self.drive = drive or (config.backend[1] if config.backend else DriveConfig())
        self.device = self.drive.name or f"{config.name}_drive"
        self._link = Link(False, LINK_CONNECT, None, 0, why="not connected yet")
        self._cmd: tuple | None = None
        self._reset_count = 0
        self._was_up = False
        self._first_advance_ns: int | None = None
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self.transport = open_transport(self.drive, self._stop)
        self.session = 1 + secrets.randbelow(self.transport.session_mask)  # this run's, as a CIP connection serial
        self.transport.session = self.session
        self.rtt_ns: deque = deque(maxlen=65536)  # command -> status round trip (Modbus: each request; CAN: sequence echo)
        self.events: list[LinkEvent] = []  # link transitions, faults (append-only)
        self.errors = 0
        self.exchanges = 0
        self._ever_up = False
        self._losses = 0
        self._reason = ""
        self._down_since: float | None = None
        self._spans: list[list[float]] = []  # controller-time [start, end] s with the link up
        self._span_open = False
        self._status_index: dict[str, int] = {}
        self._image_values: list | None = None
        self._last_update_ms = 0
        self._seen_status: dict | None = None
        super().__init__(config, plant, use_numba=False)  # the kernel is never run here

    # ---- the scan side ------------------------------------------------------------------------
    def reset(self, t_ns: int = 0) -> None:
        super().reset(t_ns)
        self._remote = {"actual_position": float(self.S[L.ENC_POS_IN]), "actual_velocity": 0.0, "average_velocity": 0.0, "position_error": 0.0}
        period = self.sample_steps * self.dt_ns
        self._next_row_ns = (t_ns // period + 1) * period  # the simulated axis's 1 ms grid
        self._x_com = (float(self.S[L.ENC_POS_IN]), 0.0)

    def advance(self, t_ns: int) -> None:
        """Apply queued effects up to t_ns, publish the command, take the drive's status."""
        if self._thread is None:
            self.start()
        if self._first_advance_ns is None:
            self._first_advance_ns = time.perf_counter_ns()
        target = t_ns // self.dt_ns
        while self.pending and self.pending[0][0] <= t_ns:
            when, _, action = self.pending.pop(0)
            self.n = max(self.n, when // self.dt_ns)
            action()
        self.n = max(self.n, target)
        state = self.state
        self._take_status()
        self._after_run()
        if self.state == AXIS_FAULTED and state != AXIS_FAULTED and not self.fault_bits & FAULT_BIT_CONNECTION:
            self._event(f"axis {self.name} faulted (AxisFault {self.fault_bits})")  # the drive's fault (a lost link says why itself)
        self._publish_command()
        self._publish_link_status()
        if self.recording:
            self._record(t_ns)

    def _record(self, t_ns: int) -> None:
        """Trace rows (`axis_vectors.TRACE_COLUMNS`) on the same 1 ms grid as a simulated axis, up to
        t_ns: the drive's latest status, held between its arrivals (every RPI), and the planner's
        command at each row's instant. The drive does not send its flows: Q1, Q2 are NaN."""
        period = self.sample_steps * self.dt_ns
        S, rows = self.S, self.trace_buffer
        while self._next_row_ns <= t_ns:
            t_s = self._next_row_ns / 1e9
            if self.state == SERVO_CONTROL:
                self._x_com = self.plan.at(t_s)
            row = rows[self._rows]
            row[L.TR_T], row[L.TR_X], row[L.TR_DX], row[L.TR_P1], row[L.TR_P2] = t_s, S[X], S[DX], S[P1], S[P2]
            row[L.TR_X_COM], row[L.TR_DX_COM] = self._x_com
            row[L.TR_Q1] = row[L.TR_Q2] = math.nan
            row[L.TR_V_COM], row[L.TR_X_PLC] = S[L.V_OUT_V], self._remote["actual_position"]
            self._rows += 1
            if self._rows == rows.shape[0]:
                self._flush()
            self._next_row_ns += period

    def _take_status(self) -> None:
        link = self._link
        t_s = self.t_s
        if not link.up:
            self._span_open = False
            grace = self._first_advance_ns is not None and time.perf_counter_ns() - self._first_advance_ns > self.drive.connect_grace_s * 1e9
            if (self._was_up or grace) and not (self.fault_bits & FAULT_BIT_CONNECTION):
                self._fault_connection(f"drive {self.transport.label}: {describe_link(link.code, link.why)}")
            return
        if self._span_open:
            self._spans[-1][1] = t_s
        else:
            self._spans.append([t_s, t_s])
            self._span_open = True
        self._was_up = True
        st = link.status
        if st is not self._seen_status:
            self._seen_status = st
            self._last_update_ms = self.t_ns // 1_000_000
        S = self.S
        S[X], S[DX], S[P1], S[P2] = st["x_in"], st["dx_in_s"], st["p1_psia"], st["p2_psia"]
        S[L.V_OUT_V], S[L.ERR_INT_IN_S], S[L.ENC_POS_IN] = st["servo_output_v"], st["integrator_error"], st["encoder_position"]
        S[L.STOP_HITS] = st["hard_stop_hits"]
        self._remote = st
        acked = (int(st["fault_reset_ack"]) - self._reset_count) & self.transport.reset_mask == 0
        if acked and st["axis_state"] == AXIS_FAULTED:
            bits = st["axis_fault"]
            S[L.FAULT] = L.FAULT_POSITION_ERROR if bits & 1 else L.FAULT_OVERTRAVEL if bits & 4 else L.FAULT_NONE
            if bits & 2 and not self.plant_fault:
                self.plant_fault = f"axis {self.name}: the drive's plant turned non-finite"
                self.state, self.fault_bits = AXIS_FAULTED, self.fault_bits | 2
        elif acked:
            S[L.FAULT] = L.FAULT_NONE

    def _fault_connection(self, why: str) -> None:
        """As a Logix axis on a lost module connection: faulted (AxisFault bit 3), motion ended,
        servo off; MAFR clears it once the link is back."""
        self._event(f"axis {self.name} faulted: {why}")
        self.state = AXIS_FAULTED
        self.fault_bits |= FAULT_BIT_CONNECTION
        self.S[L.MODE] = L.MODE_OFF
        self._end_motion(done=False)

    def _publish_command(self) -> None:
        S = self.S
        if self.state == AXIS_FAULTED:
            mode = R.MODE_OFF
        else:
            mode = {L.MODE_SERVO: R.MODE_SERVO, L.MODE_DIRECT: R.MODE_DIRECT}.get(float(S[L.MODE]), R.MODE_OFF)
        x, v = self.plan.at(self.t_s) if mode == R.MODE_SERVO else (float(S[L.ENC_POS_IN]), 0.0)
        volts = float(S[L.DIRECT_V]) if mode == R.MODE_DIRECT else 0.0
        self._cmd = (volts, mode, self._reset_count, x, v, tuple(self.gains[n] for n in R.GAIN_NAMES))

    def _feedback_in(self) -> float:
        """The drive's position: it applies no ServoPolarityBits (its gain block has none)."""
        return float(self.S[L.ENC_POS_IN])

    def _reported(self, column: int = 0, ago_updates: int = 0) -> float:
        return self._remote["actual_position" if column == 0 else "position_error"]

    def _reported_velocity(self, window: int) -> float:
        return self._remote["actual_velocity"]

    def _average_velocity(self) -> float:
        return self._remote["average_velocity"]

    def execute_mafr(self, mc: MotionControl, t_us: float) -> None:
        if not self._link.up:
            mc.error(ERR_AXIS_FAULTED)  # the connection is still down
            return
        self._reset_count += 1
        super().execute_mafr(mc, t_us)

    @property
    def connected(self) -> bool:
        return self._link.up

    # ---- link status (core.links; the I/O image and GSV MODULE) -------------------------------
    def _entry_status(self) -> int:
        if self._link.up:
            return ENTRY_RUNNING
        return ENTRY_FAULTED if self._ever_up or self._link.code not in (LINK_OK, LINK_CONNECT) else ENTRY_CONNECTING

    def attach_status(self, image, objects) -> None:
        for name, type_name in STATUS_POINTS:
            self._status_index[name] = image.add(self.device, name, "input", type_name, 0, f"status of drive {self.device}").index
        self._image_values = image.values
        objects.register("MODULE", self.device, [
            Attribute("EntryStatus", DINT, get=self._entry_status),
            Attribute("FaultCode", DINT, get=lambda: self._link.code),
            Attribute("ErrorCount", DINT, get=lambda: min(self.errors, DINT_MAX)),
            Attribute("LastUpdate", DINT, get=lambda: min(self._last_update_ms, DINT_MAX)),
            Attribute("Connected", BOOL, get=lambda: int(self._link.up)),
            Attribute("Session", DINT, get=lambda: self.session),
        ])

    def _publish_link_status(self) -> None:
        values, index = self._image_values, self._status_index
        if values is None:
            return
        link = self._link
        values[index["Connected"]] = 1 if link.up else 0
        values[index["FaultCode"]] = link.code
        values[index["ErrorCount"]] = min(self.errors, DINT_MAX)
        values[index["LastUpdate"]] = min(self._last_update_ms, DINT_MAX)

    def start_links(self) -> None:
        self.start()

    def links(self) -> list[LinkStatus]:
        spans = tuple((a, b) for a, b in self._spans)
        return [LinkStatus(self.device, self.transport.label, self._link.up, self._ever_up, self._losses, self._reason, True, spans)]

    def link_events(self) -> list[LinkEvent]:
        return self.events

    def _event(self, text: str) -> None:
        if len(self.events) < MAX_EVENTS:
            self.events.append(LinkEvent(time.time(), self.device, text))

    # ---- the bus side (own thread) ------------------------------------------------------------
    def start(self) -> None:
        if self._thread is not None:
            return
        if sys.getswitchinterval() > 0.0005:
            sys.setswitchinterval(0.0005)  # the scan's busy wait must not hold the GIL for 5 ms
        self._publish_command()
        self._thread = threading.Thread(target=self._bus, name=f"softplc-drive-{self.name}", daemon=True)
        self._thread.start()

    def close(self, timeout: float = 1.0) -> None:
        """Stop the exchange; the drive is sent servo off / 0 V first."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout)

    def _set_link(self, up: bool, code: int, status: dict | None = None, rtt_ns: int = 0, why: str = "") -> None:
        old = self._link
        if up and not old.up:
            again = f" again after {time.monotonic() - self._down_since:.2f} s" if self._down_since is not None and self._ever_up else ""
            self._ever_up = True
            self._down_since = None
            if not self._losses:
                self._reason = ""  # what delayed the first connection is no fault of the run
            self._event(f"link up{again} ({self.transport.label}, session {self.session:#x})")
        elif not up and (old.up or old.code != code or not self._reason):
            if old.up:
                self._losses += 1
                self._down_since = time.monotonic()
            self._reason = describe_link(code, why)
            if why != ACK_WAIT or old.up:  # the moments between connecting and the drive's first acknowledgement: no event
                self._event(f"link down: {self._reason}" if old.up or self._ever_up else f"not connected: {self._reason}")
        self._link = Link(up, code, status if up else old.status, time.perf_counter_ns(), rtt_ns, why)

    def _bus(self) -> None:
        d, tr = self.drive, self.transport
        rpi_ns = round(d.rpi_ms * 1e6)
        backoff = d.reconnect_ms / 1000.0
        is_open = False
        seq = secrets.randbelow(tr.seq_mask + 1)
        sent: deque = deque(maxlen=ACK_WINDOW)
        acks = 0
        next_ns = time.perf_counter_ns()
        while True:
            stopping = self._stop.is_set()
            if not is_open:
                if stopping:
                    return
                try:
                    tr.open()
                    is_open = True
                    acks = 0
                    backoff = d.reconnect_ms / 1000.0
                    next_ns = time.perf_counter_ns()
                except LinkDown as exc:
                    self.errors += 1
                    self._set_link(False, exc.code, why=str(exc))
                    self._stop.wait(backoff)
                    backoff = min(2 * backoff, d.reconnect_max_ms / 1000.0)
                    continue
            volts, mode, reset, x, v, gains = self._cmd
            if stopping:
                mode, volts = R.MODE_OFF, 0.0  # safe outputs first
            seq = (seq + 1) & tr.seq_mask
            sent.append(seq)
            try:
                status, rtt = tr.exchange((volts, mode, reset, x, v, gains), seq)
            except LinkDown as exc:
                if exc.reopen or exc.code != LINK_CONNECT:  # not: CAN waiting for the drive's first status
                    self.errors += 1
                acks = 0
                self._set_link(False, exc.code, why=str(exc))
                if stopping:
                    tr.close()
                    return
                if exc.reopen:
                    tr.close()
                    is_open = False  # a late answer must not be taken for the next request's
                    self._stop.wait(backoff)
                    backoff = min(2 * backoff, d.reconnect_max_ms / 1000.0)
                    continue
            else:
                self.exchanges += 1
                if rtt:
                    self.rtt_ns.append(rtt)
                if acks < ACKS_TO_CONNECT:  # the drive must own us and have applied our commands
                    mine = int(status["owner_session"]) == self.session and int(status["sequence_ack"]) in sent
                    acks = acks + 1 if mine else 0
                if acks >= ACKS_TO_CONNECT:
                    self._set_link(True, LINK_OK, status, rtt)
                else:
                    self._set_link(False, LINK_CONNECT, why=ACK_WAIT)
            if stopping:
                tr.close()
                return
            next_ns += rpi_ns
            now = time.perf_counter_ns()
            if next_ns > now:
                tr.idle((next_ns - now) / 1e9)
            else:
                next_ns = now  # fell behind: skip, do not burst
