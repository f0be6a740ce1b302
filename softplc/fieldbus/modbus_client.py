"""The controller as a Modbus client: it polls remote devices, each on its own RPI, without ever
making the scan wait.

Each client device of the I/O map is a `Module` (`ModbusClientDevice`): it declares its input
and output points (`<device>.<point>`), the status points below and the GSV object
`MODULE <device>` before the project compiles, so tags can alias them. `start(ctl)` (called by
`softplc.fieldbus.attach`) resolves its `tag:` entries and starts polling in the shared
client `LoopThread` (one asyncio task per device, one pymodbus client each, owned by that loop).

Data exchange with the scan (no locks, no waiting):
- the poll task publishes a new tuple (inputs, status) after every poll; the engine copies it into
  the input points in `advance` (called before every input scan) and into `tag:` inputs at the
  end of each task scan (`scan_observers`), so logic always sees values that changed between scans;
- the engine publishes the output values (output points at `advance`, `tag:` outputs at the end
  of each scan) as one tuple the poll task sends at its RPI.

Faults (connect refused or timed out, no answer within `timeout_ms`, connection lost, a
malformed answer, an exception response): the device is *faulted*: `FaultCode` != 0,
`ErrorCount` += 1, inputs keep their last value (`fault_action: hold_last`, the default for
inputs) or take their `safe_value`; outputs sent to the device are the fault values
(`safe_value`, the default, or the last value sent for `hold_last`). A timed-out or lost
connection is closed and re-opened with exponential backoff (`reconnect_ms` doubling up to
`reconnect_max_ms`); after reconnecting, the fault values are written first and the device
returns to Running (program outputs) only after a full poll cycle without error. Every transition
is an event (`events`) and each fault a minor fault (type 3, code 16) in the controller's fault
log, or a major one with `major_fault: true`. Closing sends the fault values first.

Status, readable from ladder (points `<device>.Connected` BOOL, `.FaultCode` DINT, `.ErrorCount`
DINT, `.LastUpdate` DINT, and GSV `MODULE <device>` attributes EntryStatus, FaultCode,
ErrorCount, LastUpdate, Connected):
- Connected: the link is up (TCP connected).
- FaultCode: 0 running; FAULT_CONNECT 1 could not connect; FAULT_TIMEOUT 2 no answer in time;
  FAULT_LOST 3 connection lost; FAULT_BAD_RESPONSE 4 malformed or short answer;
  16#100 + n (256 + n): the device answered Modbus exception n.
- ErrorCount: failed requests and connects since start.
- LastUpdate: controller time (ms) at which fresh good data last reached the image (0 = never).
- EntryStatus (GSV only, Logix values): 16#4000 Running, 16#3000 Connecting, 16#1000 Faulted,
  0 Standby (not started).
"""

from __future__ import annotations

import asyncio
import collections
import dataclasses
import time
from dataclasses import dataclass, field
from functools import partial

from softplc.core.datatypes import BOOL
from softplc.core.errors import SourceError
from softplc.core.io_image import IOImage
from softplc.fieldbus.device import (  # noqa: F401 - ENTRY_*, FieldbusEvent: also imported from here
    ENTRY_CONNECTING,
    ENTRY_FAULTED,
    ENTRY_RUNNING,
    ENTRY_STANDBY,
    FAULT_NONE,
    Backoff,
    DeviceItem,
    FieldbusDevice,
    FieldbusEvent,
    describe_fault,
)
from softplc.fieldbus.io_map import BIT_TABLES, DeviceSpec, EntrySpec
from softplc.fieldbus.modbus_codec import Codec
from softplc.fieldbus.tag_slots import TagSlot, resolve_slots

FAULT_CONNECT, FAULT_TIMEOUT, FAULT_LOST, FAULT_BAD_RESPONSE = 1, 2, 3, 4
FAULT_EXCEPTION = 0x100
FAULT_TEXT = {
    FAULT_CONNECT: "could not connect",
    FAULT_TIMEOUT: "no answer within the timeout",
    FAULT_LOST: "connection lost",
    FAULT_BAD_RESPONSE: "malformed answer",
}
MAX_READ = {"coil": 2000, "discrete_input": 2000, "holding_register": 125, "input_register": 125}
MAX_WRITE = {"coil": 1968, "holding_register": 123}
POINT_TYPE = {"BOOL": "BOOL", "INT": "INT", "UINT": "DINT", "DINT": "DINT", "REAL": "REAL"}


def fault_text(code: int) -> str:
    if code >= FAULT_EXCEPTION:
        return f"exception response {code - FAULT_EXCEPTION}"
    return describe_fault(FAULT_TEXT, code)


@dataclass
class ClientItem(DeviceItem):
    """One slot of an entry (a `count: n` tag entry has n)."""

    entry: EntrySpec
    table: str
    address: int
    width: int
    codec: Codec
    rpi_s: float


@dataclass
class Request:
    table: str
    address: int
    count: int
    items: list[tuple[ClientItem, int]]  # (item, offset of its first slot in the request)


@dataclass
class Group:
    rpi_s: float
    reads: list[Request] = field(default_factory=list)
    writes: list[Request] = field(default_factory=list)
    due: float = 0.0


class CommError(Exception):
    def __init__(self, code: int, message: str):
        super().__init__(message)
        self.code = code


class DeviceException(Exception):
    def __init__(self, code: int, message: str):
        super().__init__(message)
        self.code = code


def _client(dev, timeout_s: float):
    """A pymodbus async client for the device: TCP (MBAP or RTU framing) or RTU on a serial port.
    reconnect_delay=0: pymodbus must not reconnect on its own; the backoff is ours."""
    from pymodbus.client import AsyncModbusSerialClient, AsyncModbusTcpClient
    from pymodbus.framer import FramerType

    common = {"timeout": timeout_s, "retries": dev.retries, "reconnect_delay": 0, "name": f"softplc-{dev.name}"}
    if dev.serial:
        return AsyncModbusSerialClient(dev.serial, framer=FramerType.RTU, baudrate=dev.baudrate, parity=dev.parity,
                                       stopbits=dev.stopbits, bytesize=dev.bytesize, **common)
    return AsyncModbusTcpClient(dev.host, port=dev.port, framer=FramerType.RTU if dev.framer == "rtu" else FramerType.SOCKET, **common)


def _merge(items: list[ClientItem], limit: dict[str, int]) -> list[Request]:
    """Contiguous items of one table in one request, within the protocol's per-request limit."""
    out: list[Request] = []
    for item in sorted(items, key=lambda i: (i.table, i.address)):
        last = out[-1] if out else None
        if last is not None and last.table == item.table and item.address <= last.address + last.count and max(last.address + last.count, item.address + item.width) - last.address <= limit[item.table]:
            last.items.append((item, item.address - last.address))
            last.count = max(last.count, item.address + item.width - last.address)
        else:
            out.append(Request(item.table, item.address, item.width, [(item, 0)]))
    return out


class ModbusClientDevice(FieldbusDevice):
    """One polled Modbus device: its points, status, GSV object and poll task."""

    protocol = "Modbus"
    saturate_status_points = False  # as before: only the GSV attributes saturate
    _fault_text = staticmethod(fault_text)

    def __init__(self, device: DeviceSpec, entries: list[EntrySpec]):
        super().__init__()
        self.name = device.name
        self.device = device
        self.entries = [dataclasses.replace(e) for e in entries]
        self.inputs: list[ClientItem] = []
        self.outputs: list[ClientItem] = []
        self.polls = 0
        self._task = None
        self._stop: asyncio.Event | None = None
        self._loop_thread = None
        self.rtt_s: collections.deque = collections.deque(maxlen=4096)  # answered requests' round trips, s
        for e in self.entries:  # point entries become items now; tag entries in start()
            if e.point is not None:
                self._add_item(e, None, 0)

    # -- building --------------------------------------------------------------------------
    def _add_item(self, e: EntrySpec, slot: TagSlot | None, k: int) -> ClientItem:
        rpi = (e.rpi_ms or self.device.rpi_ms) / 1000.0
        direction_list = self.inputs if e.direction == "input" else self.outputs
        item = ClientItem(
            e, e.table, e.address + k * e.width, e.width, e.codec(self.device), rpi, index=len(direction_list), direction=e.direction, fault_action=e.fault_action,
            safe_value=e.safe_value, slot=slot, name=e.point or (slot.text if slot else e.tag or ""),
        )
        direction_list.append(item)
        return item

    def _declare_points(self, image: IOImage) -> None:
        for item in self.inputs + self.outputs:
            if item.entry.point is not None:
                t = POINT_TYPE[item.codec.type] if not item.codec.scaled else "REAL"
                p = image.add(self.name, item.entry.point, item.direction, t, item.safe_value if item.direction == "output" else 0, item.entry.description)
                item.point = p.index

    def _bind_tag_items(self, ctl) -> list[SourceError]:
        errors = []
        for e in self.entries:
            if e.tag is None:
                continue
            try:
                slots = resolve_slots(ctl, e.tag, e.count, e.where("tag"))
            except SourceError as exc:
                errors.append(SourceError(f"{e.label}: {exc.message}", exc.loc))
                continue
            t = slots[0].type
            if not e.type:
                if t.name not in ("BOOL", "SINT", "INT", "DINT", "REAL"):
                    errors.append(SourceError(f"{e.label}: tag '{slots[0].tag.name}' is {t.name}: give type DINT or REAL", e.where("tag")))
                    continue
                e.type = {"SINT": "INT"}.get(t.name, t.name)
            if (e.type == "BOOL") != (t is BOOL):
                errors.append(SourceError(f"{e.label}: type {e.type} does not suit tag '{e.tag}' of type {t.name}", e.where("type") if "type" in e.value_locs else e.where("tag")))
                continue
            if slots[0].tag.alias and e.direction == "input":  # sent out, a mirror is fine (a PWM point's tags)
                errors.append(SourceError(f"{e.label}: tag '{slots[0].tag.name}' already mirrors I/O point {slots[0].tag.alias}; bind a point or another tag", e.where("tag")))
                continue
            try:
                e.codec(self.device).check(e.safe_value)
            except ValueError as exc:
                errors.append(SourceError(f"{e.label}: safe_value {exc}", e.where("safe_value")))
                continue
            for k, slot in enumerate(slots):
                self._add_item(e, slot, k)
        return errors

    def groups(self) -> list[Group]:
        by_rpi: dict[float, Group] = {}
        for item in self.inputs + self.outputs:
            by_rpi.setdefault(item.rpi_s, Group(item.rpi_s))
        for rpi, g in by_rpi.items():
            g.reads = _merge([i for i in self.inputs if i.rpi_s == rpi], MAX_READ)
            g.writes = _merge([i for i in self.outputs if i.rpi_s == rpi], MAX_WRITE)
        return sorted(by_rpi.values(), key=lambda g: g.rpi_s)

    # -- lifecycle (called by fieldbus.attach / Fieldbus.close) ------------------------------
    def start(self, ctl, loop_thread, timeout: float = 2.0) -> None:
        self._start_engine_side(ctl)
        self._loop_thread = loop_thread
        loop_thread.call(self._spawn(), timeout)

    async def _spawn(self) -> None:
        self._stop = asyncio.Event()
        self._task = asyncio.create_task(self._run(), name=f"softplc-modbus-{self.name}")

    def _stop_transport(self, timeout: float) -> None:
        if self._task is not None:
            try:
                self._loop_thread.call(self._shutdown(timeout), timeout + 0.5)
            except Exception:  # noqa: BLE001 - the loop is stopped next anyway
                pass
            self._task = None

    async def _shutdown(self, timeout: float) -> None:
        """Stop polling: the poll task sends the fault values if it is connected, then closes."""
        self._stop.set()
        try:
            await asyncio.wait_for(asyncio.shield(self._task), timeout)
        except (TimeoutError, asyncio.CancelledError, Exception):  # noqa: BLE001
            self._task.cancel()
            await asyncio.gather(self._task, return_exceptions=True)

    async def _sleep(self, seconds: float) -> None:
        """Sleep, waking early when the device is being stopped."""
        try:
            await asyncio.wait_for(self._stop.wait(), max(0.0, seconds))
        except TimeoutError:
            pass

    # -- poll task (client loop thread) ------------------------------------------------------
    def _fault(self, code: int, message: str) -> None:
        """Record a failure: count it, event on a change, fault actions on the inputs, publish."""
        super()._fault(code, message)
        self._inputs = [item.safe_value if item.fault_action == "safe_value" else self._inputs[item.index] for item in self.inputs]
        self._publish_inputs(self._inputs, good=False)

    async def _run(self) -> None:
        dev = self.device
        groups = self.groups()
        self._inputs = list(self._inbound[1])
        backoff = Backoff(dev.reconnect_ms, dev.reconnect_max_ms)
        timeout = dev.timeout_ms / 1000.0
        while not self._stop.is_set():
            client = _client(dev, timeout)
            try:
                if not await client.connect():
                    raise CommError(FAULT_CONNECT, f"{dev.address} {'cannot be opened' if dev.serial else 'refused or unreachable'}")
                self.connected = True
                self._event("connected", 0, dev.address)
                if self.entry_status == ENTRY_FAULTED:  # safe outputs before anything else
                    await self._write_all(client, groups, faulted=True)
                await self._poll(client, groups)  # returns when stopping; raises CommError
                if self.outputs:  # stopping: the fault (safe) values go out first
                    await self._write_all(client, groups, faulted=True)
                self._event("closed", 0, "safe outputs sent" if self.outputs else "")
            except CommError as exc:
                if self.entry_status == ENTRY_RUNNING:  # it had been working: retry soon
                    backoff.reset()
                was_connected = self.connected
                self.connected = False
                self._fault(exc.code, str(exc))
                if was_connected:
                    self._event("disconnected", exc.code, "connection closed; reconnecting with backoff")
            except asyncio.CancelledError:
                client.close()
                self.connected = False
                raise
            except Exception as exc:  # noqa: BLE001 - nothing may kill the poll task
                self.connected = False
                self._fault(FAULT_BAD_RESPONSE, f"{type(exc).__name__}: {exc}")
            client.close()
            self.connected = False
            self._publish_inputs(self._inputs, good=False)
            if self._stop.is_set():
                break
            await self._sleep(backoff.next_delay())
        self._transport_ended()

    async def _poll(self, client, groups: list[Group]) -> None:
        """Poll until the connection fails (raises CommError)."""
        now = time.monotonic()
        for g in groups:
            g.due = now
        clean: set[int] = set()
        while not self._stop.is_set():
            now = time.monotonic()
            for gi, g in enumerate(groups):
                if g.due > now:
                    continue
                ok = True
                for req in g.reads:
                    fresh = list(self._inputs)
                    try:
                        await self._read(client, req, fresh)
                        self._inputs = fresh
                    except DeviceException as exc:
                        ok = False
                        self._fault(exc.code, str(exc))
                faulted = self.entry_status != ENTRY_RUNNING or not ok
                try:
                    await self._write_requests(client, g.writes, self._output_values(faulted))
                except DeviceException as exc:
                    ok = False
                    self._fault(exc.code, str(exc))
                self.polls += 1
                if ok:
                    clean.add(gi)
                    if self.entry_status != ENTRY_RUNNING and len(clean) == len(groups):
                        self.entry_status = ENTRY_RUNNING
                        self.fault_code = FAULT_NONE
                        self._event("running", 0, "every poll answered")
                    self._publish_inputs(self._inputs, good=self.entry_status == ENTRY_RUNNING)
                else:
                    clean.clear()
                g.due += g.rpi_s
                if g.due < now:  # fell behind (slow device): skip, do not burst
                    g.due = now + g.rpi_s
            wait = min(g.due for g in groups) - time.monotonic() if groups else 0.1
            await self._sleep(wait)

    async def _call(self, client, what: str, request):
        """Run `request()` (a pymodbus client call); CommError / DeviceException on failure."""
        from pymodbus.exceptions import (
            ConnectionException,
            ModbusException,
            ModbusIOException,
        )

        t0 = time.perf_counter()
        try:
            rr = await request()  # a disconnected client raises already when called
        except ConnectionException as exc:
            raise CommError(FAULT_LOST, f"{what}: {exc}") from None
        except ModbusIOException:
            code = FAULT_TIMEOUT if client.connected else FAULT_LOST
            raise CommError(code, f"{what}: {fault_text(code)} ({self.device.timeout_ms:g} ms)") from None
        except (ModbusException, ValueError, TimeoutError) as exc:
            raise CommError(FAULT_BAD_RESPONSE, f"{what}: {exc}") from None
        self.rtt_s.append(time.perf_counter() - t0)
        if rr is None:
            raise CommError(FAULT_BAD_RESPONSE, f"{what}: no response")
        if rr.isError():
            code = getattr(rr, "exception_code", 0)
            raise DeviceException(FAULT_EXCEPTION + code, f"{what}: exception {code}")
        return rr

    async def _read(self, client, req: Request, inputs: list) -> None:
        uid = self.device.unit_id
        fn = {"coil": client.read_coils, "discrete_input": client.read_discrete_inputs, "holding_register": client.read_holding_registers, "input_register": client.read_input_registers}[req.table]
        rr = await self._call(client, f"read {req.table} {req.address}+{req.count}", partial(fn, req.address, count=req.count, device_id=uid))
        data = rr.bits if req.table in BIT_TABLES else rr.registers
        if len(data) < req.count:
            raise CommError(FAULT_BAD_RESPONSE, f"read {req.table} {req.address}+{req.count}: {len(data)} value(s) in the answer")
        for item, off in req.items:
            if req.table in BIT_TABLES:
                inputs[item.index] = 1.0 if data[off] else 0.0
            else:
                v = item.codec.decode(data[off : off + item.width])
                inputs[item.index] = float(v)

    async def _write_requests(self, client, requests: list[Request], out: list) -> None:
        uid = self.device.unit_id
        for req in requests:
            if req.table == "coil":
                bits = [False] * req.count
                for item, off in req.items:
                    bits[off] = bool(out[item.index])
                call = partial(client.write_coil, req.address, bits[0], device_id=uid) if req.count == 1 else partial(client.write_coils, req.address, bits, device_id=uid)
            else:
                regs = [0] * req.count
                for item, off in req.items:
                    regs[off : off + item.width] = item.codec.encode(out[item.index])  # NaN -> 0 for integers
                call = partial(client.write_register, req.address, regs[0], device_id=uid) if req.count == 1 else partial(client.write_registers, req.address, regs, device_id=uid)
            await self._call(client, f"write {req.table} {req.address}+{req.count}", call)
            for item, _off in req.items:
                self._last_sent[item.index] = out[item.index]

    async def _write_all(self, client, groups: list[Group], faulted: bool) -> None:
        out = self._output_values(faulted)
        for g in groups:
            try:
                await self._write_requests(client, g.writes, out)
            except DeviceException:
                pass  # it answered: the fault stays until a clean cycle
