"""The browser view's server (softplc.apps.web): the token, the read-only view, the bind rules and
the WebSocket protocol, on the real OnlineSession of the closed-loop example (Starlette's
TestClient: no socket, no browser; tests/apps/test_web_browser.py drives a real one)."""

from __future__ import annotations

import json
import math
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("starlette")
pytest.importorskip("httpx")

from starlette.testclient import TestClient
from starlette.websockets import WebSocketDisconnect

import softplc
from softplc.apps.cli import main
from softplc.apps.online import OnlineSession
from softplc.apps.web import protocol
from softplc.apps.web.server import WS_FORBIDDEN, WebError, WebServer, bind, make_app

ROOT = Path(__file__).resolve().parents[2]
PROJECT = ROOT / "examples" / "closed_loop_pi.yaml"
TOKEN = "t0ken-for-tests"


@pytest.fixture(scope="module")
def session():
    with OnlineSession.open(PROJECT) as s:
        s.run_for(0.05)
        yield s


@pytest.fixture()
def client(session):
    with TestClient(make_app(session, TOKEN, project="closed_loop_pi")) as c:
        yield c


@pytest.fixture()
def viewer(session):
    """A client of a server started with --read-only-view."""
    with TestClient(make_app(session, TOKEN, read_only_view=True)) as c:
        yield c


def test_the_page_and_status_need_the_token(client):
    assert client.get("/").status_code == 403
    assert client.get("/?token=wrong").status_code == 403
    assert client.get("/api/status").status_code == 403
    page = client.get(f"/?token={TOKEN}")
    assert page.status_code == 200 and "softplc online" in page.text
    assert client.get(f"/api/status?token={TOKEN}").json()["mode"] == "run"
    assert client.get("/static/uPlot.iife.min.js").status_code == 200  # the page's own files are public


def test_commands_need_the_token(client, session):
    write = {"op": "write", "ref": "RampSpeed", "value": 7.5}
    assert client.post("/api/command", json=write).status_code == 403
    assert client.post("/api/command?token=nope", json=write).status_code == 403
    assert session.read("RampSpeed") == 10.0
    ok = client.post("/api/command", json=write, headers={"Authorization": f"Bearer {TOKEN}"})
    assert ok.status_code == 200 and ok.json() == {"type": "ok", "id": None, "op": "write", "result": None}
    assert session.read("RampSpeed") == 7.5
    bad = client.post(f"/api/command?token={TOKEN}", json={"op": "write", "ref": "NoSuchTag", "value": 1})
    assert bad.status_code == 400 and "NoSuchTag" in bad.json()["message"]
    client.post(f"/api/command?token={TOKEN}", json={"op": "write", "ref": "RampSpeed", "value": 10.0})


def test_read_only_view_watches_without_the_token_but_changes_nothing(viewer, session):
    assert viewer.get("/").status_code == 200
    assert viewer.get("/api/status").json()["mode"] == "run"
    assert viewer.post("/api/command", json={"op": "read", "ref": "Enable"}).json()["result"] == 1
    assert viewer.post("/api/command", json={"op": "write", "ref": "Enable", "value": 0}).status_code == 403
    with viewer.websocket_connect("/ws") as ws:
        hello = ws.receive_json()
        assert hello["type"] == "hello" and hello["can_write"] is False
        ws.send_json({"id": 1, "op": "set_mode", "mode": "program"})
        answer = _answer(ws, 1)
        assert answer["type"] == "error" and "access token" in answer["message"]
    assert session.mode == "run" and session.read("Enable") == 1


def test_websocket_without_the_token_is_refused(client):
    with pytest.raises(WebSocketDisconnect) as exc, client.websocket_connect("/ws?token=wrong") as ws:
        ws.receive_json()
    assert exc.value.code == WS_FORBIDDEN


def _answer(ws, rid: int | None) -> dict:
    """The reply to request `rid` (updates arrive in between)."""
    for _ in range(50):
        msg = ws.receive_json()
        if msg["type"] in ("ok", "error") and msg["id"] == rid:
            return msg
    raise AssertionError(f"no reply to request {rid}")


def _update(ws, want) -> dict:
    for _ in range(50):
        msg = ws.receive_json()
        if msg["type"] == "update" and want(msg):
            return msg
    raise AssertionError("no such update")


def test_websocket_protocol_hello_subscribe_update_command(client, session):
    with client.websocket_connect(f"/ws?token={TOKEN}") as ws:
        hello = ws.receive_json()
        assert hello["type"] == "hello" and hello["can_write"] is True and hello["project"] == "closed_loop_pi"
        assert [(r["program"], r["routine"]) for r in hello["routines"]] == [("MainProgram", "Main")]
        assert hello["routines"][0]["rungs"][0]["text"].startswith("XIC(Enable)")
        names = {n["name"] for n in hello["tag_tree"]}
        assert {"Enable", "Xact", "Hold"} <= names
        hold = next(n for n in hello["tag_tree"] if n["name"] == "Hold")
        assert {c["name"] for c in hold["children"]} >= {"PRE", "ACC", "DN"}
        ws.send_json({"id": 1, "op": "subscribe", "tags": ["Enable", "Hold.PRE", "Xact"], "rate_hz": 20})
        assert _answer(ws, 1)["type"] == "ok"
        up = _update(ws, lambda m: "tags" in m)
        assert up["tags"]["Enable"] == 1 and up["tags"]["Hold.PRE"] == 500
        assert up["status"]["mode"] == "run" and "MainTask" in up["status"]["tasks"]
        ws.send_json({"id": 2, "op": "write", "ref": "RampSpeed", "value": 3.0})
        assert _answer(ws, 2) == {"type": "ok", "id": 2, "op": "write", "result": None}
        assert session.read("RampSpeed") == 3.0
        ws.send_json({"id": 3, "op": "write", "ref": "RampSpeed", "value": 10.0})
        assert _answer(ws, 3)["type"] == "ok"


def test_websocket_errors_are_messages_and_the_connection_stays(client):
    with client.websocket_connect(f"/ws?token={TOKEN}") as ws:
        ws.receive_json()
        ws.send_text("not json")
        assert _answer(ws, None)["message"].startswith("not JSON")
        ws.send_bytes(b'{"op": "status"}')
        assert _answer(ws, None)["message"].startswith("not JSON")
        for rid, msg, needle in [
            (1, {"op": "frobnicate"}, "unknown op 'frobnicate'"),
            (2, {"op": "write", "ref": "Nope", "value": 1}, "Nope"),
            (3, {"op": "step", "scans": 0}, "'scans' must be an integer"),
            (4, {"op": "set_mode", "mode": "remote"}, "'mode' must be"),
            (5, {"op": "subscribe", "rate_hz": 1000}, "'rate_hz' must be"),
            (6, {"op": "write", "ref": "Enable"}, "'value' is missing"),
        ]:
            ws.send_json({"id": rid, **msg})
            answer = _answer(ws, rid)
            assert answer["type"] == "error" and needle in answer["message"], answer
        ws.send_json({"id": 9, "op": "subscribe", "tags": ["Enable", "Nope"]})
        assert _answer(ws, 9)["type"] == "ok"
        up = _update(ws, lambda m: "tags" in m)
        assert up["tags"] == {"Enable": 1} and "Nope" in up["tag_errors"]["Nope"]
        ws.send_json({"id": 10, "op": "read", "ref": "Enable"})
        assert _answer(ws, 10)["result"] == 1  # still connected


def test_jsonable_makes_non_finite_floats_javascript_names():
    assert protocol.jsonable({"a": math.nan, "b": (math.inf, -math.inf), 3: 1.5}) == {"a": "NaN", "b": ["Infinity", "-Infinity"], "3": 1.5}
    json.dumps(protocol.jsonable([math.nan]), allow_nan=False)


def test_bind_is_loopback_unless_allowed_and_a_busy_port_is_one_error():
    with pytest.raises(WebError, match="reachable from other machines.*--allow-remote"):
        bind("0.0.0.0", 0)
    sock = bind("127.0.0.1", 0)
    try:
        with pytest.raises(WebError, match=r"cannot listen: the port is in use"):
            bind("127.0.0.1", sock.getsockname()[1])
    finally:
        sock.close()


def test_web_server_serves_on_a_free_port_and_stops(session):
    server = WebServer(session, bind("127.0.0.1", 0), token=TOKEN).start()
    try:
        assert server.url == f"http://127.0.0.1:{server.port}/?token={TOKEN}"
        import urllib.request

        deadline = time.monotonic() + 5
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{server.port}/api/status?token={TOKEN}", timeout=2) as r:
                    assert json.loads(r.read())["mode"] == "run"
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.05)
    finally:
        server.stop()
    with pytest.raises(OSError):
        socket.create_connection(("127.0.0.1", server.port), timeout=1).close()


def test_serve_refuses_a_remote_address_and_a_busy_port_in_one_line(capsys):
    assert main(["serve", str(PROJECT), "--http", "0.0.0.0:0"]) == 2
    assert capsys.readouterr().err.strip().endswith("add --allow-remote to serve it anyway")
    busy = bind("127.0.0.1", 0)
    try:
        assert main(["serve", str(PROJECT), "--http", f"127.0.0.1:{busy.getsockname()[1]}"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert err == [f"softplc: --http 127.0.0.1:{busy.getsockname()[1]}: cannot listen: the port is in use"]
    finally:
        busy.close()
    assert main(["serve", str(PROJECT), "--http", "127.0.0.1:99999"]) == 2
    assert "port '99999' is not a number 0..65535" in capsys.readouterr().err


@pytest.fixture(scope="module")
def warm_kernel() -> None:
    """The co-simulation kernel compiled into the numba cache if it is cold (a fresh machine: ~20
    s), so that the subprocesses below load it within their requests' timeouts."""
    softplc.load(PROJECT).run_for(0.002)


def test_serve_prints_the_url_with_the_token_and_stops_cleanly_on_sigint(warm_kernel):
    proc = subprocess.Popen([sys.executable, "-m", "softplc", "serve", str(PROJECT), "--http", "127.0.0.1:0", "--realtime"],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        assert "http://127.0.0.1:" in line and "/?token=" in line, line
        url = line.split(" is at ")[1].strip()
        import urllib.request

        # (status waits for a scan boundary: the first scan loads numba's cached kernel, seconds on a loaded host)
        with urllib.request.urlopen(url.replace("/?", "/api/status?"), timeout=20) as r:
            assert json.loads(r.read())["realtime"] is True
        proc.send_signal(signal.SIGINT)
        _out, err = proc.communicate(timeout=15)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "stopped at t = " in err


def _request(ws, rid: int, op: str, **args):
    ws.send_json({"id": rid, "op": op, **args})
    return _answer(ws, rid)


def test_websocket_pause_step_breakpoints_mode_and_rung_states(client, session):
    with client.websocket_connect(f"/ws?token={TOKEN}") as ws:
        ws.receive_json()
        assert _request(ws, 1, "pause")["type"] == "ok"
        before = session.status()
        assert before["paused"] is True
        assert _request(ws, 2, "step", scans=3)["type"] == "ok"
        after = session.status()
        assert after["scan_count"] == before["scan_count"] + 3 and after["time_s"] > before["time_s"]
        bp = _request(ws, 3, "add_breakpoint", condition="Xerr > 100.0 AND Enable")
        assert bp["type"] == "ok" and isinstance(bp["result"], int)
        bad = _request(ws, 4, "add_breakpoint", condition="Xerr >")
        assert bad["type"] == "error" and "<breakpoint>:1:" in bad["message"]
        up = _update(ws, lambda m: m.get("breakpoints"))
        assert [b["condition"] for b in up["breakpoints"]] == ["Xerr > 100.0 AND Enable"]
        assert _request(ws, 5, "remove_breakpoint", bp_id=bp["result"])["type"] == "ok"
        assert "no breakpoint" in _request(ws, 6, "remove_breakpoint", bp_id=bp["result"])["message"]
        assert _request(ws, 7, "subscribe", routine={"program": "MainProgram", "routine": "Main"})["type"] == "ok"
        assert _request(ws, 8, "step", scans=1)["type"] == "ok"
        rungs = _update(ws, lambda m: "routine" in m)["routine"]["rungs"]
        assert len(rungs) == 7 and rungs[0]["elements"][0]["mnemonic"] == "XIC"
        assert rungs[0]["elements"][0]["power_in"] is True and rungs[0]["elements"][0]["values"] == [1]  # Enable
        assert rungs[6]["branches"]["items"][1]["kind"] == "branch"
        assert _request(ws, 9, "set_mode", mode="program")["type"] == "ok" and session.mode == "program"
        assert _request(ws, 10, "set_mode", mode="run")["type"] == "ok" and session.mode == "run"
        assert _request(ws, 11, "resume")["type"] == "ok" and session.paused is False
    deadline = time.monotonic() + 5  # the client is gone: its routine is no longer watched (once the server saw it go)
    while any(e["power_in"] is not None for e in session.rung_states("MainProgram", "Main")[0]["elements"]):
        assert time.monotonic() < deadline, "power flow still captured with no client watching"
        time.sleep(0.02)


def test_rung_updates_carry_logix_operand_labels(client):
    with client.websocket_connect(f"/ws?token={TOKEN}") as ws:
        ws.receive_json()
        ws.send_json({"id": 1, "op": "subscribe", "routine": {"program": "MainProgram", "routine": "Main"}})
        up = _update(ws, lambda m: "routine" in m)
    elements = [e for r in up["routine"]["rungs"] for e in r["elements"]]
    labelled = {e["mnemonic"]: dict(zip(e["labels"], e["operands"], strict=True)) for e in reversed(elements)}  # the first of each
    assert labelled["TON"] == {"Timer": "Hold", "Preset": "500", "Accum": "0"}
    assert labelled["EQU"]["Source A"] == "AxisState"
    assert labelled["GSV"] == {"Class Name": "AXIS", "Instance Name": "Axis1", "Attribute Name": "ActualPosition", "Dest": "Xact"}
    assert labelled["MAM"]["Speed"] == "RampSpeed" and labelled["MAM"]["Merge Speed"] == "Programmed"
    assert next(e for e in elements if e["mnemonic"] == "XIC")["labels"] == [None]  # a contact: its tag alone, as Studio


def test_the_trend_is_sampled_in_simulated_time_and_sent_in_batches(client, session):
    with client.websocket_connect(f"/ws?token={TOKEN}") as ws:
        ws.receive_json()
        ws.send_json({"id": 1, "op": "subscribe", "trend": ["Xact", "Xcmd", "Hold"], "trend_ms": 5})
        assert _answer(ws, 1)["type"] == "ok"
        session.run_for(0.1)  # 100 simulated ms between two updates
        batches = []
        while sum(len(b["t"]) for b in batches) < 20:
            batches.append(_update(ws, lambda m: "trend" in m)["trend"])
        ws.send_json({"id": 2, "op": "subscribe", "trend_ms": 0})
        assert "trend_ms" in _answer(ws, 2)["message"]
    t = [x for b in batches for x in b["t"]]
    periods = [int(x * 1e9) // 5_000_000 for x in t]
    assert periods == sorted(set(periods))  # one sample per 5 ms of simulated time, in time order
    assert min(b - a for a, b in zip(t, t[1:])) < 0.006 and len(t) >= 20  # many between two updates (10 Hz)
    assert all(len(b["values"]["Xact"]) == len(b["t"]) for b in batches) and "Hold" in batches[0]["errors"]


@pytest.mark.parametrize("paused", [False, True])
def test_run_with_http_holds_while_paused_from_the_page_and_stops_on_sigint(paused, warm_kernel):
    """SIGINT ends `run --http` as it ends `run` (exit 130, at a scan boundary), the page
    connected, the session running or held paused from the page."""
    from websockets.sync.client import connect

    proc = subprocess.Popen([sys.executable, "-m", "softplc", "run", str(PROJECT), "--for", "60", "--realtime", "--http", "127.0.0.1:0"],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        url = proc.stdout.readline().split(" is at ")[1].strip()
        base, token = url.split("/?token=")
        import urllib.request

        def call(op: str) -> dict:
            req = urllib.request.Request(f"{base}/api/command?token={token}", data=json.dumps({"op": op}).encode(), method="POST",
                                         headers={"Content-Type": "application/json"})
            with urllib.request.urlopen(req, timeout=30) as r:
                return json.loads(r.read())

        assert call("pause")["type"] == "ok"
        t1 = call("status")["result"]["time_s"]
        time.sleep(0.3)
        status = call("status")["result"]
        assert status["paused"] is True and status["time_s"] == t1  # simulated time frozen, the run held
        assert call("resume")["type"] == "ok"
        time.sleep(0.3)
        assert call("status")["result"]["time_s"] > t1
        with connect(f"ws://{base.split('//')[1]}/ws?token={token}", open_timeout=10) as ws:
            assert json.loads(ws.recv(timeout=10))["type"] == "hello"
            ws.send(json.dumps({"id": 1, "op": "subscribe", "routine": {"program": "MainProgram", "routine": "Main"}, "tags": ["Xact"]}))
            if paused:
                ws.send(json.dumps({"id": 2, "op": "pause"}))
            while (msg := json.loads(ws.recv(timeout=10)))["type"] != "update" or msg["status"]["paused"] is not paused:
                pass
            proc.send_signal(signal.SIGINT)
            out, err = proc.communicate(timeout=15)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert "stopped by SIGINT" in out and "Traceback" not in err
