"""Studio 5000 L5X import and export (softplc.project.l5x_*): the round trips on the shipped
examples and on the L5X files in tests/project/l5x/, what an import reads, what it reports as
unsupported and where, hostile XML, and an independent reader (the `l5x` package) of exports."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

import softplc
from softplc.apps.cli import main
from softplc.compile.compiler import CompileOptions
from softplc.core.errors import SourceErrors
from softplc.core.tags import Place
from softplc.core.values import read_value
from softplc.project.l5x_convert import export_project, import_l5x
from softplc.project.l5x_read import read_l5x

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).parent / "l5x"
FEATURES = HERE / "features.L5X"
PROGRAM_EXPORT = HERE / "program_export.L5X"
FILE_INSTRUCTIONS = HERE / "file_instructions.L5X"  # FAL FSC SRT SQO SQI FOR BRK MCR TONR UID UIE EOT
REAL = sorted((HERE / "real").glob("*.L5X"))
EXAMPLES = sorted(ROOT.glob("examples/*.yaml")) + sorted(ROOT.glob("examples/*/*.yaml"))
ALLOW = CompileOptions(unsupported_faults=True)


def _value(ctl, tag) -> object:
    if tag.alias_for is not None:
        return None
    return read_value(ctl.initial_memory, Place(tag, tag.type, tag.dims, dict(tag.base)))


def _tags(ctl, specs, scope) -> dict:
    out = {}
    for ts in specs:
        tag = ctl.db.lookup(ts.name, scope)
        out[ts.name] = (tag.type.name, tag.dims, _value(ctl, tag), ts.external_access, ts.description, ts.alias_for, ts.constant, ts.alias)
    return out


def _files(value, base: Path):
    """Relative file names in add-on settings as absolute paths (they are rewritten per file)."""
    if isinstance(value, dict):
        return {str(k): (str((base / v).resolve()) if k == "plant" and isinstance(v, str) else _files(v, base)) for k, v in value.items()}
    if isinstance(value, list):
        return [_files(v, base) for v in value]
    return value


def dump(ctl) -> dict:
    """What a project is, from its built controller: the same for the same project."""
    spec = ctl.spec
    settings = {k: spec.controller.get(k) for k in ("cost_model", "scan_overhead_us", "jitter", "wallclock_epoch")}
    return {
        "name": spec.name,
        "settings": _files(dict(settings), spec.path.parent),
        "sections": _files({str(k): v for k, v in spec.sections.items()}, spec.path.parent),
        "types": {u.name: [(m, t.name.upper(), t.dims, d) for m, t, d in u.members] for u in spec.types},
        "aois": [(a.name, a.parameters, [(g.text, g.comment) for g in a.rungs], a.description) for a in spec.aois],
        "tags": _tags(ctl, spec.tags, None),
        "tasks": [(t.name, t.type, t.period_ms, t.priority, t.watchdog_ms, t.programs, t.description) for t in spec.tasks],
        "programs": {p.name: (p.main, p.fault, p.inhibited, p.description, _tags(ctl, p.tags, p.name),
                              [(r.name, r.description, [(g.text, g.comment) for g in r.rungs]) for r in p.routines])
                     for p in spec.programs.values()},
    }


#: dump() of each shipped example that loads, from the load that selects it for SHIPPED (a load
#: is ~0.2-0.5 s; the round-trip test compares with this one instead of loading it once more)
ORIGINAL_DUMPS: dict[Path, dict] = {}


def _loadable(path: Path) -> bool:
    try:
        ctl = softplc.load(path)
    except SourceErrors:
        return False
    ORIGINAL_DUMPS[path] = dump(ctl)
    return True


SHIPPED = [p for p in EXAMPLES if _loadable(p)]


@pytest.mark.parametrize("project", SHIPPED, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_shipped_example_round_trips(project: Path, tmp_path: Path) -> None:
    """import(export(p)) is p: loaded from the L5X and from the YAML imported from it."""
    original = ORIGINAL_DUMPS[project]  # dump(softplc.load(project))
    (tmp_path / "sub").mkdir()  # another folder than the project's: the plant file's name is rewritten
    l5x = export_project(project, tmp_path / "sub" / "p.L5X")
    from_l5x = softplc.load(l5x)
    assert not from_l5x.unsupported
    assert dump(from_l5x) == original
    yaml_back = import_l5x(l5x, tmp_path / "back.yaml")
    assert dump(softplc.load(yaml_back)) == original


def _motion_trace(project: Path, seconds: float) -> np.ndarray:
    ctl = softplc.load(project)
    axis = ctl.module("M02AE").axes[0]
    axis.recording = True
    ctl.run_for(seconds)
    return axis.trace()


@pytest.mark.parametrize("name", ["pi", "vsc", "fuzzy"])
def test_dissertation_programs_trace_identically_from_l5x(name: str, tmp_path: Path) -> None:
    """The dissertation's controllers exported to L5X and run from it: bit-identical traces."""
    project = ROOT / "examples" / f"{name}.yaml"
    l5x = export_project(project, tmp_path / f"{name}.L5X")
    direct, exported = _motion_trace(project, 0.4), _motion_trace(l5x, 0.4)
    assert direct.shape[0] >= 400
    assert np.array_equal(direct, exported)


def test_scan_trace_identical_from_l5x(tmp_path: Path) -> None:
    """A logic-only example: every tag after 2000 scans, the same from its L5X export."""
    project = ROOT / "examples" / "logic_demo.yaml"
    a, b = softplc.load(project), softplc.load(export_project(project, tmp_path / "d.L5X"))
    for ctl in (a, b):
        ctl.scan(2000)
    names = [t.name for t in a.spec.tags]
    assert [a.read(n) for n in names] == [b.read(n) for n in names]
    assert a.time_s == b.time_s


# -- what an import reads ------------------------------------------------------------------------
def test_features_read_as_written() -> None:
    ctl = softplc.load(FEATURES, options=ALLOW)
    assert ctl.spec.name == "Features" and ctl.spec.controller["processor_type"] == "1756-L83E"
    assert ctl.spec.controller["description"] == "Test controller: every L5X element softplc reads"
    # Decorated values in every radix, L5K-only values, TIMER/COUNTER control words
    assert [ctl.read(n) for n in ("Start", "Word", "Mask", "Letter", "Perms", "Big")] == [1, -16, 5, 65, 0o644, 123456789012]
    assert math.isclose(ctl.read("Gain"), 0.0025, rel_tol=1e-6)
    assert ctl.read("Table") == [[1.0, 2.0, 3.0], [4.0, 5.0, 6.5]]
    assert ctl.read("Presets") == [100, 200, 300]
    assert [i for i, b in enumerate(ctl.read("Bits")) if b] == [3, 63]  # L5K packs a BOOL array 32 to a DINT
    assert ctl.read("Delay.PRE") == 1500 and ctl.read("Parts.DN") == 1 and ctl.read("Parts.ACC") == 10
    # a UDT with BIT members on a hidden SINT host, nested in another UDT
    valve = next(u for u in ctl.spec.types if u.name == "Valve")
    assert [m for m, _, _ in valve.members] == ["Open", "Opened", "Closed", "Travel", "Position", "History"]
    assert valve.members[0][2] == "command: open"
    assert ctl.read("Cell1.Inlet.Opened") == 1 and ctl.read("Cell1.Inlet.Travel.PRE") == 3000 and ctl.read("Cell1.Inlet.History") == [0, 0, 0, 7]
    # aliases: a bit, a member, an array element; external access, constant, descriptions
    assert ctl.read("Bit4") == 1 and ctl.read("InletOpened") == 1 and ctl.read("Row1") == 200
    # a user string type (StringFamily) with an L5K-only value; a PID tag (all zero in L5K)
    assert ctl.read("Name") == "abc" and ctl.tag("Name").type.members["DATA"].dims == (20,)
    assert ctl.read("Loop1.KP") == 0.0 and ctl.read("Loop1.DATA") == [0.0] * 17
    tags = {t.name: t for t in ctl.spec.tags}
    assert tags["Word"].external_access == "ReadOnly" and tags["Mask"].external_access == "None" and tags["Start"].external_access == "ReadWrite"
    assert tags["Mask"].constant and not tags["Word"].constant
    assert tags["Bit4"].description == "a bit alias" and tags["Cell1"].description == "first cell"
    # tasks, programs, routines, comments
    tasks = {t.name: t for t in ctl.spec.tasks}
    assert set(tasks) == {"MainTask", "Fast"}
    assert (tasks["Fast"].type, tasks["Fast"].period_ms, tasks["Fast"].priority, tasks["Fast"].watchdog_ms) == ("periodic", 10.0, 5, 10.0)
    main_prog = ctl.spec.programs["MainProgram"]
    assert (main_prog.main, main_prog.fault, main_prog.description) == ("MainRoutine", "Fault", "the main program")
    assert ctl.spec.programs["Spare"].inhibited
    rungs = main_prog.routines[0].rungs
    assert rungs[0].comment == "count parts while Start is on;\nthe counter is done at 10"
    assert [r.name for r in main_prog.routines] == ["MainRoutine", "Sub", "Fault"]  # the ST routine is left out


def test_features_run_with_allow_unsupported() -> None:
    """The supported parts run; the inhibited program never scans; DDT faults when reached."""
    ctl = softplc.load(FEATURES, options=ALLOW)
    assert ctl.tag("Local:1:I").type.name == "AB_1756_DI_I_0"  # a module's input tag: a plain tag, its type from the Decorated data
    ctl.scan(1, task="Fast")
    assert ctl.read("Presets[0]") == 101  # Logger, the periodic task's program
    assert ctl.read("Inputs") == 5  # XIC(Local:1:I.Data.2)MOV(Local:1:I.Data,Inputs)
    assert ctl.read("Presets[2]") == 300  # Spare: inhibited
    ctl.run_for(0.01)
    assert ctl.mode == "faulted"
    fault = ctl.faults.major[0]
    assert (fault.type, fault.code, fault.instruction) == (4, 90, "DDT(Word,Mask,Word,DdtCtl,1,0,DdtCtl,1,0)")
    assert ctl.read("Parts.ACC") == 10 and ctl.read("Flag", "MainProgram") == 1  # rung 0 ran before the fault
    assert ctl.read("Presets[1]") == 42  # MOV(Local,Row1) through the alias


def _line_of(path: Path, needle: str) -> int:
    return next(i for i, line in enumerate(path.read_text(encoding="utf-8-sig").splitlines(), 1) if needle in line)


def test_check_lists_unsupported_items_located(capsys) -> None:
    assert main(["check", str(FEATURES)]) == 2
    err = capsys.readouterr().err.splitlines()
    needles = [  # (the element's text, col, the message's start)
        ('Name="DI16"', 1, "module 'DI16'"),
        ('Number="4" Type="I"', 1, "rung 4 of routine 'MainRoutine' is in an online-edit state"),
        ('Name="Calc" Type="ST"', 1, "Structured Text routine 'Calc'"),
        ('FaultRoutineName="Fault"', 1, "program 'MainProgram' fault routine 'Fault'"),
        ('Name="Trigger" Type="EVENT"', 1, "event task 'Trigger'"),
        # instructions: the rung text's line, the instruction's column in it (after <![CDATA[)
        ("DDT(Word", 11, "instruction 'DDT' in MainProgram/MainRoutine rung 3"),
        # another form of an instruction softplc has (an operand count it does not implement)
        ("ADD(1,2,Inputs,Presets[0])", 21, "instruction 'ADD' with 4 operands (softplc implements the form with 3) in Spare/Main rung 1"),
        ('<ForceData Format="L5K">', 1, "tag 'Perms' has forces installed"),
    ]
    expected = [f"{FEATURES}:{_line_of(FEATURES, needle)}:{col}: unsupported: {message}" for needle, col, message in needles]
    for prefix in expected:
        assert any(line.startswith(prefix) for line in err), prefix
    assert err[-1].startswith("8 item(s) softplc cannot run: --allow-unsupported")


def test_run_refuses_unsupported_unless_allowed(capsys) -> None:
    assert main(["run", str(FEATURES), "--for", "0.01"]) == 2
    assert "unsupported: instruction 'DDT'" in capsys.readouterr().err
    assert main(["run", str(FEATURES), "--for", "0.01", "--allow-unsupported"]) == 1  # the DDT's major fault
    assert "MAJOR fault 4/90" in capsys.readouterr().out


def test_program_export_with_context(tmp_path: Path) -> None:
    """A single-program export: its context tags and types, a continuous task added to run it."""
    ctl = softplc.load(PROGRAM_EXPORT)
    assert [(t.name, t.type, t.programs) for t in ctl.spec.tasks] == [("MainTask", "continuous", ["Mixer"])]
    ctl.run_for(1.0)
    assert ctl.read("Agitator.Speed") == 25.0 and ctl.read("Running", "Mixer") == 1 and ctl.read("Agitator.Run") == 1
    ctl.run_for(1.5)
    assert ctl.read("MixTime.DN", "Mixer") == 1 and ctl.read("Running", "Mixer") == 0 and ctl.read("Agitator.Speed") == 0.0


@pytest.mark.parametrize("path", [FEATURES, PROGRAM_EXPORT, FILE_INSTRUCTIONS, *REAL], ids=lambda p: p.name)
def test_export_of_import_keeps_rungs_tags_values_comments(path: Path, tmp_path: Path) -> None:
    """export(import(x)) keeps every rung text, tag, value and comment softplc reads from x."""
    yaml_path = import_l5x(path, tmp_path / "p.yaml", allow_unsupported=True)
    again = export_project(yaml_path, tmp_path / "again.L5X", allow_unsupported=True)
    first = softplc.load(path, options=ALLOW)
    second = softplc.load(again, options=ALLOW)
    a, b = dump(first), dump(second)
    for key in ("types", "aois", "tags", "programs"):
        assert a[key] == b[key], key
    assert [t[:5] + t[6:] for t in a["tasks"]] == [t[:5] + t[6:] for t in b["tasks"]]


def test_file_and_program_control_instructions_run_from_l5x(tmp_path: Path) -> None:
    """The L5X forms of the file, sequencer, program-control and FBD timer instructions import,
    run with Logix semantics, and export back with the same rung texts."""
    ctl = softplc.load(FILE_INSTRUCTIONS)
    ctl.scan(1)
    p = "MainProgram"
    assert ctl.read("Dst", p) == [9, 7, 5, 3]  # FAL, ALL mode, before the SRT sorted Src
    assert ctl.read("Found", p) == 1 and ctl.read("FscCtl.IN", p) == 1  # FSC found the 3 at [1]
    assert ctl.read("Src", p) == [1, 2, 3, 4]  # SRT
    assert ctl.read("Sum", p) == 0 + 1 + 2 + 100  # FOR 0..3 left by BRK at 2, then the ADD between UID and UIE
    assert ctl.read("ZoneOut", p) == 1 and ctl.read("Transition", p) == 1  # Zone true: the MCR zone runs normally
    assert ctl.read("Delay.EN", p) == 1 and ctl.read("Delay.EnableOut", p) == 1
    ctl.write("Step", 1, p)
    ctl.write("Zone", 0, p)
    ctl.scan(1)
    assert ctl.read("Out", p) == 0x11 and ctl.read("SeqCtl.POS", p) == 1 and ctl.read("InStep", p) == 1  # SQO then SQI
    assert ctl.read("ZoneOut", p) == 0 and ctl.read("Transition", p) == 0  # the zone ran false
    ctl.run_for(0.6)
    assert ctl.read("Delay.DN", p) == 1  # TONR's PRE 500 ms
    again = export_project(import_l5x(FILE_INSTRUCTIONS, tmp_path / "p.yaml"), tmp_path / "again.L5X")
    texts = [r.text for r in softplc.load(again).spec.programs[p].routines[0].rungs]
    assert texts == [r.text for r in ctl.spec.programs[p].routines[0].rungs] and texts[0].startswith("FAL(FalCtl,4,0,ALL,")


def test_real_exports_run(tmp_path: Path) -> None:
    """Every importable routine of the real exports runs (the rest is reported)."""
    for path in REAL:
        ctl = softplc.load(path, options=ALLOW)
        assert ctl.spec.programs, path
        ctl.scan(3)


def test_real_rung_export_values() -> None:
    """L5Sharp's rung export: an Octal-radix DINT and its rung, run."""
    ctl = softplc.load(HERE / "real" / "Rung0_from_Main.L5X")
    assert ctl.read("LocalDint", "NProgram") == 1234
    ctl.write("LocalBool", 1, "NProgram")
    ctl.write("LocalDint", 0, "NProgram")
    ctl.scan(1)
    assert ctl.read("LocalDint", "NProgram") == 1234


# -- mistakes and hostile input ------------------------------------------------------------------
def _l5x(tmp_path: Path, body: str, name: str = "x.L5X") -> Path:
    path = tmp_path / name
    path.write_text(body, encoding="utf-8")
    return path


MINIMAL = """<?xml version="1.0" encoding="UTF-8" standalone="yes"?>
<RSLogix5000Content SchemaRevision="1.0" SoftwareRevision="33.01" TargetName="M" TargetType="Controller" ContainsContext="false">
<Controller Use="Target" Name="M" ProcessorType="1756-L83E">
<Tags>
TAGS
</Tags>
<Programs>
<Program Name="P" MainRoutineName="R" Disabled="false">
<Routines>
<Routine Name="R" Type="RLL">
<RLLContent>
<Rung Number="0" Type="N">
<Text>
<![CDATA[RUNG]]>
</Text>
</Rung>
</RLLContent>
</Routine>
</Routines>
</Program>
</Programs>
<Tasks>
<Task Name="T" Type="CONTINUOUS" Priority="10" Watchdog="500">
<ScheduledPrograms>
<ScheduledProgram Name="P"/>
</ScheduledPrograms>
</Task>
</Tasks>
</Controller>
</RSLogix5000Content>
"""
DINT_TAG = '<Tag Name="A" TagType="Base" DataType="DINT" Radix="Decimal" ExternalAccess="Read/Write"/>'


def _check(tmp_path: Path, body: str, capsys) -> tuple[int, str]:
    code = main(["check", str(_l5x(tmp_path, body))])
    return code, capsys.readouterr().err.strip()


@pytest.mark.parametrize("body, where, message", [
    (MINIMAL.replace("TAGS", DINT_TAG).replace("RUNG", "XIC(A.0)OTE(A.1"), (14, 26), "unclosed '('"),
    (MINIMAL.replace("TAGS", DINT_TAG).replace("RUNG", "MOV(1,Nope);"), (14, 17), "undefined tag 'Nope'"),
    (MINIMAL.replace("TAGS", '<Tag Name="A" TagType="Base" DataType="DINT" Dimensions="4 0 2"/>').replace("RUNG", "NOP();"), (5, 1), "dimension"),
    (MINIMAL.replace("TAGS", '<Tag Name="A" TagType="Base" DataType="DINT" Dimensions="x"/>').replace("RUNG", "NOP();"), (5, 1), "bad Dimensions 'x'"),
    (MINIMAL.replace("TAGS", DINT_TAG + '\n<Tag Name="B" TagType="Base" DataType="DINT">\n<Data Format="Decorated">\n<DataValue DataType="DINT" Radix="Decimal" Value="12x"/>\n</Data>\n</Tag>').replace("RUNG", "NOP();"),
     (7, 1), "initial value of tag 'B': cannot read '12x' as DINT"),
    (MINIMAL.replace("TAGS", DINT_TAG).replace("RUNG", "NOP();").replace("</Tags>", "</Tag>"), (6, 3), "malformed XML: mismatched tag"),
    ("<Root/>", (1, 1), "not an L5X export"),
])
def test_mistakes_are_located_one_line_errors(tmp_path: Path, capsys, body: str, where: tuple[int, int], message: str) -> None:
    code, err = _check(tmp_path, body, capsys)
    assert code == 2
    first = err.splitlines()[0]
    assert first.startswith(f"{tmp_path / 'x.L5X'}:{where[0]}:{where[1]}: "), first
    assert message in first


def test_unknown_data_type_of_a_udt_member_is_reported(tmp_path: Path, capsys) -> None:
    body = MINIMAL.replace("<Tags>", '<DataTypes>\n<DataType Name="U" Family="NoFamily" Class="User">\n<Members>\n'
                           '<Member Name="X" DataType="NOSUCH" Dimension="0" Radix="Decimal" Hidden="false"/>\n</Members>\n</DataType>\n</DataTypes>\n<Tags>')
    body = body.replace("TAGS", '<Tag Name="A" TagType="Base" DataType="U"/>').replace("RUNG", "NOP();")
    code, err = _check(tmp_path, body, capsys)
    assert code == 2
    assert f"{tmp_path / 'x.L5X'}:5:1: unsupported: type 'U' uses NOSUCH, which softplc does not have" in err


@pytest.mark.parametrize("doctype", [
    ('<!DOCTYPE lolz [<!ENTITY lol "lol"><!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">'
     '<!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">]>'),  # billion laughs
    '<!DOCTYPE r [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>',  # external entity
    '<!DOCTYPE r SYSTEM "http://127.0.0.1:9/evil.dtd">',  # external DTD
])
def test_hostile_xml_is_refused(tmp_path: Path, capsys, doctype: str) -> None:
    body = MINIMAL.replace("?>\n", "?>\n" + doctype + "\n", 1).replace("TAGS", DINT_TAG).replace("RUNG", "NOP();")
    code, err = _check(tmp_path, body, capsys)
    assert code == 2
    assert re.fullmatch(re.escape(f"{tmp_path / 'x.L5X'}:2:") + r"\d+: a DOCTYPE declaration is not allowed in an L5X file \(Studio 5000 writes none; "
                        r"entities could expand without bound\)", err), err


def test_deep_nesting_is_refused(tmp_path: Path, capsys) -> None:
    body = MINIMAL.replace("TAGS", "<a>" * 1000 + "</a>" * 1000).replace("RUNG", "NOP();")
    code, err = _check(tmp_path, body, capsys)
    assert code == 2 and "XML nested deeper than 200 elements" in err and err.count("\n") == 0


# -- the CLI and an independent reader ------------------------------------------------------------
def test_cli_import_and_export(tmp_path: Path, capsys) -> None:
    out = tmp_path / "mixer.yaml"
    assert main(["import", str(PROGRAM_EXPORT), "--out", str(out)]) == 0
    text = out.read_text(encoding="utf-8")
    assert "XIC(StartMix)[TON(MixTime,?,?),XIO(MixTime.DN)OTE(Running)];" in text and "run the agitator for the mixing time" in text
    assert main(["import", str(FEATURES), "--out", str(tmp_path / "f.yaml")]) == 2  # unsupported parts: refused ...
    assert not (tmp_path / "f.yaml").exists()
    assert main(["import", str(FEATURES), "--out", str(tmp_path / "f.yaml"), "--allow-unsupported"]) == 0  # ... or left out
    l5x = tmp_path / "mixer.L5X"
    assert main(["export", str(out), "--out", str(l5x)]) == 0
    raw = l5x.read_bytes()
    assert raw.startswith(b"\xef\xbb\xbf<?xml") and b"\r\n" in raw
    capsys.readouterr()
    assert main(["check", str(l5x)]) == 0


def test_l5x_package_reads_exports(tmp_path: Path) -> None:
    """The PyPI `l5x` package opens softplc's export and sees the same tags, values and rungs."""
    l5x = pytest.importorskip("l5x")
    project = ROOT / "examples" / "closed_loop_pi.yaml"
    path = export_project(project, tmp_path / "pi.L5X")
    ctl = softplc.load(project)
    other = l5x.Project(str(path))
    names = [t.name for t in ctl.spec.tags]
    axes = list(ctl.spec.sections["axes"])
    assert other.controller.tags.names == axes + ["MotionGroup"] + names  # the axes' AXIS_SERVO tags in their motion group
    assert other.modules.names == ["Local", "M02AE_1"] and other.modules["Local"].ports.names == [1, 2]
    for name in names:
        tag = other.controller.tags[name]
        mine = ctl.db.lookup(name)
        assert tag.data_type == mine.type.name
        assert tag.value == pytest.approx(_value(ctl, mine)), name
        assert (tag.description or "") == next(t.description for t in ctl.spec.tags if t.name == name)
    for prog in ctl.spec.programs.values():
        assert [t.name for t in prog.tags] == other.programs[prog.name].tags.names
        element = other.programs[prog.name].element
        for routine in prog.routines:
            found = next(r for r in element.iter("Routine") if r.attrib["Name"] == routine.name)
            texts = [rung.find("Text")[0].text for rung in found.iter("Rung")]
            assert texts == [r.text for r in routine.rungs]


def test_export_refuses_unsupported_without_the_flag(tmp_path: Path) -> None:
    with pytest.raises(SourceErrors, match="unsupported: instruction 'DDT'"):
        export_project(FEATURES, tmp_path / "f.L5X")


def test_check_stays_light() -> None:
    """`softplc check PROJECT.yaml` loads no XML machinery (the L5X modules load with an L5X file)."""
    import subprocess
    import sys

    code = ("import sys; from softplc.apps.cli import main; main(['check', 'examples/logic_demo.yaml']); "
            "print(sorted(m for m in sys.modules if 'l5x' in m or m.startswith('xml')))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"


def test_settings_comment_cannot_break_the_xml(tmp_path: Path) -> None:
    """A description with '--' and ']]>' in the project survives the export and its import."""
    project = tmp_path / "p.yaml"
    project.write_text(
        'controller: {name: C, description: "a -- b ]]> c", wallclock_epoch: "2003-10-21T00:00:00--00:00"}\n'
        'tags: {A: {type: DINT, description: "x ]]> y --"}}\n'
        'tasks: [{name: T, type: continuous, programs: [P]}]\n'
        'programs: {P: {main: R, routines: {R: [{text: "NOP();", comment: "]]>--"}]}}}\n', encoding="utf-8")
    with pytest.raises(SourceErrors):  # the epoch is no date: the export checks the project first
        export_project(project, tmp_path / "p.L5X")
    project.write_text(project.read_text().replace("--00:00", "+00:00"), encoding="utf-8")
    path = export_project(project, tmp_path / "p.L5X")
    doc, _ = read_l5x(path)
    assert doc["controller"]["description"] == "a -- b ]]> c"
    assert dump(softplc.load(path)) == dump(softplc.load(project))
    assert re.search(r"<!--softplc .*-->", path.read_text(encoding="utf-8-sig"))


def test_rung_that_does_not_compile_is_a_fault_when_allowed(tmp_path: Path, capsys) -> None:
    """--allow-unsupported: a rung naming what the import left out runs as major fault 4/90;
    its compiled part (here TON's preset and prescan) does not run either."""
    body = MINIMAL.replace("TAGS", '<Tag Name="T" TagType="Base" DataType="TIMER"/>').replace("RUNG", "TON(T,700,0)OTE(LeftOut);")
    path = _l5x(tmp_path, body)
    assert main(["check", str(path)]) == 2
    assert main(["check", str(path), "--allow-unsupported"]) == 0
    err = capsys.readouterr().err
    assert f"{path}:14:27: unsupported: rung 0 of P/R does not compile, a major fault when it executes: undefined tag 'LeftOut'" in err
    ctl = softplc.load(path, options=ALLOW)
    assert ctl.read("T.PRE") == 0
    ctl.scan(1)
    assert ctl.mode == "faulted" and (ctl.faults.major[0].type, ctl.faults.major[0].code, ctl.faults.major[0].rung) == (4, 90, 0)


def test_module_io_tag_binds_with_an_io_map(tmp_path: Path, capsys) -> None:
    """A module's input tag read from the L5X (`Local:1:I`) is a plain tag an I/O map binds."""
    io = tmp_path / "io.yaml"
    io.write_text('devices:\n  hmi: {role: server, host: 127.0.0.1, port: 5020, unit_id: 1}\n'
                  'entries:\n  - {tag: "Local:1:I.Data", device: hmi, table: holding_register, address: 0, type: DINT}\n', encoding="utf-8")
    assert main(["check", str(FEATURES), "--allow-unsupported", "--io", str(io)]) == 0  # opens no socket
    assert "OK" in capsys.readouterr().out


AOI_PROJECT = """controller: {name: A}
types:
  Debounce: {EnableIn: BOOL, EnableOut: BOOL, Raw: BOOL, Clean: BOOL, Filter: TIMER}
aois:
  Debounce:
    description: on after Raw has been on 20 ms
    parameters:
      Raw: {usage: Input, required: true}
      Clean: {usage: Output, required: true}
      Counter: {usage: InOut, required: true, type: DINT}
    logic:
      - XIC(Raw)TON(Filter,20,0);
      - {text: "XIC(Filter.DN)OTE(Clean);", comment: done}
      - ADD(Counter,1,Counter);
tags: {In: BOOL, Gate: BOOL, Word: DINT, Out: BOOL, Cnt: DINT, D1: Debounce}
tasks: [{name: T, type: periodic, period_ms: 1, programs: [P]}]
programs:
  P:
    main: R
    routines:
      R: ["XIC(Gate)Debounce(D1,In,Word.3,Cnt)OTE(Out);"]
"""


def _aoi_run(path: Path) -> list:
    ctl = softplc.load(path)
    rows = []
    for gate, raw, seconds in ((0, 1, 0.005), (1, 0, 0.005), (1, 1, 0.010), (1, 1, 0.015), (0, 1, 0.003)):
        ctl.write("Gate", gate)
        ctl.write("In", raw)
        ctl.run_for(seconds)
        rows.append([ctl.read(n) for n in ("Cnt", "Word", "Out", "D1.EnableIn", "D1.EnableOut", "D1.Filter.ACC")])
    return rows


def test_ladder_aoi_runs_expanded_and_round_trips(tmp_path: Path) -> None:
    """A ladder AOI: EnableIn from the rung, Input copied in, Output copied out (to a bit),
    InOut the argument's storage, the logic's TON on the instance's local tag; EnableIn false:
    the logic does not run, EnableOut and the rung out are false. The same from its L5X export
    and from the YAML imported from that."""
    project = tmp_path / "aoi.yaml"
    project.write_text(AOI_PROJECT, encoding="utf-8")
    rows = _aoi_run(project)
    assert rows[0] == [0, 0, 0, 0, 0, 0]  # gate off: nothing runs (5 scans)
    assert rows[1][0] == 5 and rows[1][2:5] == [1, 1, 1]  # gate on: 5 calls, EnableOut drives Out
    assert rows[3][1] == 8 and rows[3][5] == 20  # Raw on 20 ms: Clean copied to Word.3
    assert rows[4][2:5] == [0, 0, 0] and rows[4][0] == rows[3][0]  # gate off again: no call
    l5x = export_project(project, tmp_path / "aoi.L5X")
    assert "<AddOnInstructionDefinition Name=\"Debounce\"" in l5x.read_text(encoding="utf-8-sig")
    back = import_l5x(l5x, tmp_path / "back.yaml")
    assert _aoi_run(l5x) == rows and _aoi_run(back) == rows
    assert dump(softplc.load(back)) | {"settings": None} == dump(softplc.load(project)) | {"settings": None}


def test_aoi_logic_mistake_is_located_in_the_aoi(tmp_path: Path) -> None:
    project = tmp_path / "aoi.yaml"
    project.write_text(AOI_PROJECT.replace("ADD(Counter,1,Counter);", "ADD(Counter,1,Nope);"), encoding="utf-8")
    with pytest.raises(SourceErrors) as info:
        softplc.load(project)
    text = str(info.value)
    line = next(i for i, l in enumerate(AOI_PROJECT.splitlines(), 1) if "ADD(Counter" in l)
    assert text.startswith(f"{project}:{line}:") and "undefined tag 'Nope'" in text


def test_mcr_in_aoi_logic_is_a_located_error(tmp_path: Path) -> None:
    """An MCR zone belongs to the routine whose rungs it makes false, not to an AOI's logic."""
    project = tmp_path / "aoi.yaml"
    project.write_text(AOI_PROJECT.replace("ADD(Counter,1,Counter);", "NOP()MCR();"), encoding="utf-8")
    with pytest.raises(SourceErrors) as info:
        softplc.load(project)
    line = next(i for i, l in enumerate(AOI_PROJECT.splitlines(), 1) if "ADD(Counter" in l)
    assert str(info.value).startswith(f"{project}:{line}:") and "MCR in an Add-On Instruction's logic" in str(info.value)
