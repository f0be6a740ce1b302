"""`softplc plant-server`: the command line of the networked drive (`softplc.drive.plant_server`,
docs/hil.md): options, the Modbus server and CAN endpoint it starts, signals, the summary.

Every option is checked before anything is compiled or bound; a mistake is one line on stderr
and exit status 2 (`SoftPLCError`, printed by `softplc.apps.cli.main`). A server on an address
other machines reach (not 127.0.0.0/8, ::1 or localhost) needs `--allow-remote`: the drive has no
authentication, so whoever reaches it moves the cylinder; with it a warning says so.

`--for S` counts from the server's start (the plant itself still rests until the first write
unless `--free-run`). SIGINT / SIGTERM (`main` runs it under `signals.stop_on_signals`) stop the
simulation; the server and the CAN side close (the drive goes servo off there), the summary is
printed on stderr and `main` exits 130 / 143.
"""

from __future__ import annotations

import math
import re
import sys
import threading
import time
from pathlib import Path

import numpy as np

from softplc.apps import console
from softplc.core.errors import (
    ErrorCollector,
    SoftPLCError,
    SourceError,
    SourceErrors,
    one_line,
    shorten,
)
from softplc.core.yaml_source import load_yaml
from softplc.drive.plant_server import CanDriveEndpoint, PlantServer
from softplc.fieldbus.io_map import host_problem, is_loopback
from softplc.motion.axis import AxisConfig
from softplc.motion.axis_config import parse_axes
from softplc.plant.params import DEFAULT_PARAMS_PATH, load_plant_params
from softplc.scan.realtime import fifo_permitted, realtime_thread

DEFAULT_MODBUS = "127.0.0.1:5021"
#: CAN node ids: frame ids are a function base + N (drive.can_frames) and must stay 11-bit
NODE_IDS = (1, 127)
MAX_CHUNK_US = 1_000_000  # a chunk is the drive's time step on the wall clock: at most 1 s
CHANNEL_RE = re.compile(r"[A-Za-z0-9_.-]{1,64}")
PORT_RE = re.compile(r"[0-9]{1,5}")


class UsageError(SoftPLCError):
    """A plant-server option is wrong: one line, exit status 2."""

    def __init__(self, message: str):
        super().__init__(f"softplc plant-server: {one_line(message)}")


def _quote(text: str) -> str:
    return repr(shorten(one_line(str(text))))


def format_address(host: str, port: int) -> str:
    """HOST:PORT, an IPv6 address in brackets."""
    return f"[{host}]:{port}" if ":" in host else f"{host}:{port}"


def parse_address(text: str, option: str = "--modbus", default_host: str = "127.0.0.1", zero_port: bool = True) -> tuple[str, int]:
    """HOST:PORT, [IPv6]:PORT or PORT -> (host, port), checked: the host an IPv4 / IPv6 address or
    a host name, the port 0..65535 (1..65535 with `zero_port` False); else `UsageError`."""
    text = str(text).strip()
    if text.startswith("["):
        m = re.fullmatch(r"\[([^\]]*)\](?::(.*))?", text)
        if m is None:
            raise UsageError(f"{option}: {_quote(text)} is not HOST:PORT or [IPv6]:PORT")
        host, port = m.group(1), m.group(2)
        if ":" not in host or host_problem(host) is not None:
            raise UsageError(f"{option}: {_quote(host)} in brackets is not an IPv6 address")
    elif text.count(":") > 1:
        if host_problem(text) is None:
            raise UsageError(f"{option}: {_quote(text)} has no port: write an IPv6 address in brackets, [{text}]:PORT")
        raise UsageError(f"{option}: {_quote(text)} is not HOST:PORT (an IPv6 address goes in brackets: [::1]:5021)")
    elif ":" in text:
        host, _, port = text.partition(":")
        if not host:
            raise UsageError(f"{option}: {_quote(text)} has no host: HOST:PORT, e.g. 127.0.0.1:5021")
    elif PORT_RE.fullmatch(text):
        host, port = default_host, text
    else:
        raise UsageError(f"{option}: {_quote(text)} has no port: HOST:PORT, e.g. {text or '127.0.0.1'}:5021")
    if port is None or port == "":
        raise UsageError(f"{option}: {_quote(text)} has no port: HOST:PORT")
    if (problem := host_problem(host)) is not None:
        raise UsageError(f"{option}: host {_quote(host)} {problem}")
    low = 0 if zero_port else 1
    if not PORT_RE.fullmatch(port) or not low <= int(port) <= 65535:
        raise UsageError(f"{option}: port {_quote(port)} is not a number {low}..65535" + (" (0 = any free port)" if zero_port else ""))
    return host, int(port)


def parse_can(text: str, default_channel: str) -> tuple[str, int, str]:
    """`--can socketcand:HOST:PORT[:CHANNEL]` (the prefix optional, as in a drive's `can:`) ->
    (host, port, channel), checked; the port 1..65535 (a hub to connect to)."""
    spec = str(text).strip()
    rest = spec.removeprefix("socketcand:")
    channel = default_channel
    m = re.fullmatch(r"(\[[^\]]*\]:[^:]*|[^:\[\]]*:[^:]*)(?::([^:]*))?", rest)
    if m is None:
        raise UsageError(f"--can: {_quote(spec)} is not socketcand:HOST:PORT[:CHANNEL] (e.g. socketcand:127.0.0.1:29536)")
    if m.group(2):
        channel = m.group(2)
    host, port = parse_address(m.group(1), "--can", zero_port=False)
    return host, port, check_channel(channel, "--can")


def check_channel(name: str, option: str = "--can-channel") -> str:
    if not CHANNEL_RE.fullmatch(name):
        raise UsageError(f"{option}: channel {_quote(name)} must be 1..64 letters, digits, '_', '.' or '-' (e.g. can0)")
    return name


def exposure_warning(what: str, host: str, port: int) -> str:
    return (f"plant-server: warning: {what} on {format_address(host, port)} serves an unauthenticated valve drive: "
            f"anyone reaching {format_address(host, port)} can move the cylinder")


def check_options(args) -> dict:
    """Every option checked (one `UsageError` for the first mistake); the addresses parsed:
    {'modbus': (host, port) | None, 'can': (host, port, channel) | None, 'hub': (host, port) | None}."""
    can_spec, hub_addr = getattr(args, "can", None), getattr(args, "can_hub", None)
    if can_spec is not None and hub_addr is not None:
        raise UsageError("--can and --can-hub: give one (--can-hub starts the hub --can would connect to)")
    modbus = args.modbus if args.modbus is not None else (None if can_spec is not None or hub_addr is not None else DEFAULT_MODBUS)
    out: dict = {"modbus": parse_address(modbus, "--modbus") if modbus is not None else None, "can": None, "hub": None}
    channel = check_channel(args.can_channel)
    if can_spec is not None:
        out["can"] = parse_can(can_spec, channel)
    if hub_addr is not None:
        out["hub"] = parse_address(hub_addr, "--can-hub")
    if not NODE_IDS[0] <= args.node_id <= NODE_IDS[1]:
        raise UsageError(f"--node-id must be {NODE_IDS[0]}..{NODE_IDS[1]} (CAN frame ids are base + node id, 11 bits), not {args.node_id}")
    if not args.can_period_ms > 0:
        raise UsageError(f"--can-period-ms must be > 0, not {args.can_period_ms:g}")
    if not args.watchdog_ms >= 0:
        raise UsageError(f"--watchdog-ms must be >= 0 (0 = off), not {args.watchdog_ms:g}")
    if not 0 < args.chunk_us <= MAX_CHUNK_US:
        raise UsageError(f"--chunk-us must be 1..{MAX_CHUNK_US} µs, not {args.chunk_us}")
    if args.seconds is not None and not args.seconds >= 0:
        raise UsageError(f"--for must be >= 0, not {args.seconds:g}")
    if getattr(args, "rt_priority", None) is not None and not fifo_permitted():
        raise UsageError(f"--rt-priority {args.rt_priority}: SCHED_FIFO needs root or CAP_SYS_NICE "
                         "(or an rtprio limit in /etc/security/limits.conf); run without it")
    allow_remote = getattr(args, "allow_remote", False)
    for option, addr in (("--modbus", out["modbus"]), ("--can-hub", out["hub"])):
        if addr is not None and not is_loopback(addr[0]) and not allow_remote:
            raise UsageError(f"{option} {format_address(*addr)} is reachable from other machines and the drive has no "
                             "authentication (anyone reaching it can move the cylinder): add --allow-remote to serve it anyway")
    return out


def load_axis_config(path: str | Path | None, name: str | None = None) -> AxisConfig:
    """The `axes:` entry `name` (or the first) of a project file; defaults without a file."""
    if path is None:
        return AxisConfig(name or "Axis1")
    doc = load_yaml(path)
    errors = ErrorCollector()
    axes = parse_axes(doc.get("axes") if hasattr(doc, "get") else None, errors, getattr(doc, "loc", None))
    if errors.errors:
        raise SourceErrors(errors.errors)
    if not axes:
        raise SourceErrors([SourceError(f"no axes: in {path}", None)])
    if name is None:
        return axes[0]
    for a in axes:
        if a.name.casefold() == name.casefold():
            return a
    raise SourceErrors([SourceError(f"no axis '{name}' in {path}", None)])


def servo_kernel_cold() -> bool:
    """Whether the first step of the drive's axis compiles the co-simulation kernel: numba's
    cache (its dispatcher's public `stats.cache_path`) holds no index for the kernel yet. False
    when that cannot be told (`core.numeric` still says so if a compile takes long)."""
    try:
        from softplc.motion.cosim import numba_cosim

        entry = numba_cosim().run
        dispatcher = getattr(entry, "dispatcher", entry)  # before its first call: the wrapper that compiles it
        if dispatcher.signatures:
            return False  # compiled in this process already
        return not any(Path(dispatcher.stats.cache_path).glob(f"*.{dispatcher.py_func.__name__}-*.nbi"))
    except Exception:  # noqa: BLE001 - a notice only
        return False


def _listen_error(exc: Exception, host: str, port: int) -> SoftPLCError:
    """A bind failure (PlantServer's OSError without an errno, or the hub's) as one line."""
    text = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
    if not text.startswith("plant-server: "):
        text = f"plant-server: cannot listen on {format_address(host, port)}: {text}"
    return SoftPLCError(one_line(text))


def say(text: str) -> None:
    """One timestamped console line (stdout): `HH:MM:SS.mmm plant-server: text`."""
    console.say(text, sys.stdout, "plant-server")


def main(args) -> int:
    """`softplc plant-server PLANT.yaml --modbus HOST:PORT | --can socketcand:HOST:PORT[:CH] | --can-hub HOST:PORT ...`"""
    addrs = check_options(args)
    plant_path = args.plant or DEFAULT_PARAMS_PATH
    plant = load_plant_params(plant_path)
    cfg = load_axis_config(args.axis_config, args.axis)
    stop = getattr(args, "stop", None)  # cli.main's signals.StopRequest

    def stopping() -> bool:
        return stop is not None and stop.requested

    if servo_kernel_cold() and not stopping():
        print("plant-server: compiling the plant kernel (first run only) ...", file=sys.stderr, flush=True)
    host, port = addrs["modbus"] or ("127.0.0.1", 0)
    try:
        srv = PlantServer(plant, cfg, host, port, watchdog_ms=args.watchdog_ms, chunk_us=args.chunk_us, free_run=args.free_run, log=say)
    except ValueError as exc:  # the axis refuses this plant or these settings (e.g. a solenoid-valve plant)
        raise SoftPLCError(one_line(f"plant-server: {plant_path}: {exc}")) from None
    t_start = time.monotonic()
    timer = None
    if args.seconds is not None:  # counted from here, the server's start, whether or not a controller writes
        timer = threading.Timer(args.seconds, srv.stop)
        timer.daemon = True
        timer.start()
    if stop is not None:
        stop.attach(srv.stop)  # at once if a signal came while loading or compiling
    tail = f"(axis {cfg.name}, servo {cfg.servo_period_us} µs, chunk {args.chunk_us} µs, watchdog {args.watchdog_ms:g} ms)"
    hub = endpoint = None
    try:
        if addrs["modbus"] and not stopping():
            try:
                srv.start_server()
            except OSError as exc:
                raise _listen_error(exc, host, port) from None
            say(f"listening on {format_address(host, srv.port)} {tail}")
            if not is_loopback(host):
                print(exposure_warning("Modbus TCP", host, srv.port), file=sys.stderr, flush=True)
        if (addrs["can"] or addrs["hub"]) and not stopping():
            if addrs["hub"]:
                from softplc.fieldbus.can_hub import CanHub

                hh, hp = addrs["hub"]
                hub = CanHub(hh, hp, allow_remote=getattr(args, "allow_remote", False))
                try:
                    hub.start()
                except OSError as exc:
                    raise _listen_error(exc, hh, hp) from None
                chost, cport, channel = hh, hub.port, args.can_channel
                say(f"CAN hub listening on {format_address(hh, hub.port)}")
                if not is_loopback(hh):
                    print(exposure_warning("the CAN hub", hh, hub.port), file=sys.stderr, flush=True)
            else:
                chost, cport, channel = addrs["can"]
            endpoint = CanDriveEndpoint(srv, chost, cport, channel, args.node_id, args.can_period_ms)
            endpoint.start()
            deadline = time.monotonic() + 5.0
            while not endpoint.connected.wait(0.05) and time.monotonic() < deadline and not stopping():
                pass  # up to 5 s for the hub, a signal ending the wait
            ok = endpoint.connected.is_set()
            say(f"CAN socketcand:{format_address(chost, cport)}:{channel} node {args.node_id}, status every {args.can_period_ms:g} ms, "
                f"{'connected' if ok else 'not connected yet (retrying)'} {tail}")
        with realtime_thread(getattr(args, "rt_priority", None)):
            srv.run(math.inf)  # until srv.stop(): the --for timer or a signal
    finally:
        if timer is not None:
            timer.cancel()
        if endpoint is not None:
            endpoint.close()
        srv.close()  # the drive's servo off, the server closed
        if hub is not None:
            hub.stop()
    s = srv.stats
    lat = np.asarray(s.lateness_us) if s.lateness_us else np.zeros(1)
    ended = f"; stopped by {stop.name} after {time.monotonic() - t_start:.3f} s (plant time {srv.axis.t_s:.3f} s)" if stopping() else ""
    print(f"plant-server: {s.chunks} chunks, lateness median {np.median(lat):.0f} µs, p99 {np.percentile(lat, 99):.0f} µs, "
          f"max {s.max_late_us:.0f} µs, {s.late_chunks} behind; {s.requests} requests, {s.exceptions} exceptions, "
          f"{s.watchdog_trips} watchdog trips, {s.refused} writes refused (not the owner), {s.plant_resets} plant resets"
          + (f"; CAN {s.can_rx} frames in, {s.can_tx} status cycles out, {s.can_malformed} malformed" if endpoint else "")
          + ended, file=sys.stderr, flush=True)
    return 0
