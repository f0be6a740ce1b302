"""Bit instructions XIC XIO OTE OTL OTU ONS OSR OSF: rung true, rung false and prescan.

Semantics: shared/notes/logix-semantics.md §2 and the `softplc.instructions.bits` docstring.
Prescan is checked on the controller `plc(...)` returns (prescan done, no scan yet), starting
from initial values given in the tag declarations.
"""

from __future__ import annotations

import pytest

from softplc.compile.compiler import CompileOptions

B0 = {"type": "BOOL", "value": 0}
B1 = {"type": "BOOL", "value": 1}


def scan_with(ctl, **values):
    for k, v in values.items():
        ctl.write(k, v)
    ctl.scan(1)


@pytest.mark.parametrize("a, out", [(0, 0), (1, 1)])
def test_xic_passes_the_bit(plc, a, out):
    ctl = plc({"a": "BOOL", "o": "BOOL"}, ["XIC(a)OTE(o);"])
    scan_with(ctl, a=a)
    assert ctl.read("o") == out


@pytest.mark.parametrize("a, out", [(0, 1), (1, 0)])
def test_xio_inverts_the_bit(plc, a, out):
    ctl = plc({"a": "BOOL", "o": "BOOL"}, ["XIO(a)OTE(o);"])
    scan_with(ctl, a=a)
    assert ctl.read("o") == out


def test_examine_instructions_do_not_evaluate_when_rung_is_false(plc):
    # the second XIC/XIO sits behind a false one: counted false, and the rung stays false
    ctl = plc({"a": "BOOL", "b": "BOOL", "o": "BOOL", "p": "BOOL"},
              ["XIC(a)XIO(b)OTE(o);", "XIC(a)XIC(b)OTE(p);"], options=CompileOptions(counts=True))
    scan_with(ctl, a=0, b=0)
    assert ctl.read("o") == 0 and ctl.read("p") == 0
    xio = next(s.id for s in ctl.sites if s.mnemonic == "XIO")
    assert ctl.counts_false[xio] == 1 and ctl.counts_true[xio] == 0


def test_xic_xio_prescan_leave_their_bits(plc):
    ctl = plc({"a": B1, "b": B1, "o": "BOOL"}, ["XIC(a)XIO(b)OTE(o);"])
    assert ctl.read("a") == 1 and ctl.read("b") == 1


def test_ote_follows_rung_and_clears_on_prescan(plc):
    ctl = plc({"a": "BOOL", "o": B1}, ["XIC(a)OTE(o);"])
    assert ctl.read("o") == 0  # prescan cleared it
    scan_with(ctl, a=1)
    assert ctl.read("o") == 1
    scan_with(ctl, a=0)
    assert ctl.read("o") == 0


def test_ote_on_integer_bits_including_sign_bit(plc):
    ctl = plc({"a": "BOOL", "w": "DINT", "s": "SINT", "n": "INT"},
              ["XIC(a)OTE(w.5);", "XIC(a)OTE(w.31);", "XIC(a)OTE(s.7);", "XIC(a)OTE(n.15);"])
    scan_with(ctl, a=1)
    assert ctl.read("w") == (1 << 5) - (1 << 31)
    assert ctl.read("s") == -128 and ctl.read("n") == -32768
    assert ctl.read("w.31") == 1 and ctl.read("w.5") == 1 and ctl.read("w.4") == 0
    scan_with(ctl, a=0)
    assert (ctl.read("w"), ctl.read("s"), ctl.read("n")) == (0, 0, 0)


def test_ote_bit_leaves_other_bits(plc):
    ctl = plc({"a": "BOOL", "w": {"type": "DINT", "value": -1}}, ["XIC(a)OTE(w.3);"])
    assert ctl.read("w") == -1 & ~8  # prescan cleared bit 3 only
    scan_with(ctl, a=1)
    assert ctl.read("w") == -1


def test_xic_on_integer_bit(plc):
    ctl = plc({"w": "DINT", "o": "BOOL", "p": "BOOL"}, ["XIC(w.2)OTE(o);", "XIC(w.31)OTE(p);"])
    scan_with(ctl, w=4)
    assert ctl.read("o") == 1 and ctl.read("p") == 0
    scan_with(ctl, w=-(2**31))
    assert ctl.read("o") == 0 and ctl.read("p") == 1


def test_otl_otu_latch_and_retain(plc):
    ctl = plc({"set": "BOOL", "rst": "BOOL", "o": B1}, ["XIC(set)OTL(o);", "XIC(rst)OTU(o);"])
    assert ctl.read("o") == 1  # prescan does not touch a latched bit
    scan_with(ctl, set=0, rst=1)
    assert ctl.read("o") == 0
    scan_with(ctl, rst=0)
    assert ctl.read("o") == 0  # OTU rung false: unchanged
    scan_with(ctl, set=1)
    assert ctl.read("o") == 1
    scan_with(ctl, set=0)
    assert ctl.read("o") == 1  # OTL rung false: unchanged


def test_ons_fires_once_per_rising_rung(plc):
    ctl = plc({"a": "BOOL", "st": "BOOL", "n": "DINT"}, ["XIC(a)ONS(st)ADD(n,1,n);"])
    assert ctl.read("st") == 1  # prescan sets the storage bit
    scan_with(ctl, a=1)
    assert ctl.read("n") == 0  # rung already true at the first scan: no false edge
    scan_with(ctl, a=0)
    assert ctl.read("st") == 0
    for _ in range(3):
        scan_with(ctl, a=1)
    assert ctl.read("n") == 1 and ctl.read("st") == 1
    scan_with(ctl, a=0)
    scan_with(ctl, a=1)
    assert ctl.read("n") == 2


def test_osr_output_bit_for_one_scan(plc):
    ctl = plc({"a": "BOOL", "st": "BOOL", "o": B1}, ["XIC(a)OSR(st,o);"])
    assert ctl.read("st") == 1 and ctl.read("o") == 0  # prescan: storage set, output cleared
    scan_with(ctl, a=1)
    assert ctl.read("o") == 0  # no edge seen on the first scan
    scan_with(ctl, a=0)
    assert (ctl.read("st"), ctl.read("o")) == (0, 0)
    scan_with(ctl, a=1)
    assert (ctl.read("st"), ctl.read("o")) == (1, 1)
    scan_with(ctl, a=1)
    assert ctl.read("o") == 0


def test_osr_rung_condition_out_is_rung_in(plc):
    ctl = plc({"a": "BOOL", "st": "BOOL", "o": "BOOL", "q": "BOOL"}, ["XIC(a)OSR(st,o)OTE(q);"])
    scan_with(ctl, a=1)
    scan_with(ctl, a=1)
    assert ctl.read("q") == 1  # OSR passes its rung-condition-in


def test_osf_output_bit_on_falling_rung(plc):
    ctl = plc({"a": "BOOL", "st": B1, "o": B1}, ["XIC(a)OSF(st,o);"])
    assert (ctl.read("st"), ctl.read("o")) == (0, 0)  # prescan clears both
    scan_with(ctl, a=0)
    assert ctl.read("o") == 0  # false with no true history: no edge
    scan_with(ctl, a=1)
    assert (ctl.read("st"), ctl.read("o")) == (1, 0)
    scan_with(ctl, a=0)
    assert (ctl.read("st"), ctl.read("o")) == (0, 1)
    scan_with(ctl, a=0)
    assert ctl.read("o") == 0


# -- branches -------------------------------------------------------------------------------

@pytest.mark.parametrize("a, b, c, out", [(0, 0, 0, 0), (1, 0, 0, 1), (0, 1, 0, 0), (0, 1, 1, 1), (1, 1, 1, 1)])
def test_branch_ors_its_legs(plc, a, b, c, out):
    ctl = plc({"a": "BOOL", "b": "BOOL", "c": "BOOL", "o": "BOOL"}, ["[XIC(a),XIC(b)XIC(c)]OTE(o);"])
    scan_with(ctl, a=a, b=b, c=c)
    assert ctl.read("o") == out


def test_nested_branches(plc):
    rung = "XIC(en)[[XIC(a),XIC(b)]XIC(c),XIC(d)[XIC(e),XIO(f)]]OTE(o);"
    tags = {n: "BOOL" for n in ("en", "a", "b", "c", "d", "e", "f", "o")}
    ctl = plc(tags, [rung])

    def expect(v):
        return v["en"] and (((v["a"] or v["b"]) and v["c"]) or (v["d"] and (v["e"] or not v["f"])))

    import itertools
    for bits in itertools.product((0, 1), repeat=7):
        v = dict(zip(("en", "a", "b", "c", "d", "e", "f"), bits))
        scan_with(ctl, **v)
        assert ctl.read("o") == int(bool(expect(v))), v


def test_empty_leg_is_a_wire(plc):
    ctl = plc({"a": "BOOL", "en": "BOOL", "o": "BOOL"}, ["XIC(en)[XIC(a),]OTE(o);"])
    scan_with(ctl, en=1, a=0)
    assert ctl.read("o") == 1  # the empty leg passes the rung-condition-in
    scan_with(ctl, en=0)
    assert ctl.read("o") == 0


def test_outputs_on_branch_legs_get_the_legs_condition(plc):
    ctl = plc({"a": "BOOL", "b": "BOOL", "o1": "BOOL", "o2": "BOOL", "o3": "BOOL"},
              ["XIC(a)[XIC(b)OTE(o1),OTE(o2)]OTE(o3);"])
    scan_with(ctl, a=1, b=0)
    assert (ctl.read("o1"), ctl.read("o2"), ctl.read("o3")) == (0, 1, 1)
    scan_with(ctl, a=0, b=1)
    assert (ctl.read("o1"), ctl.read("o2"), ctl.read("o3")) == (0, 0, 0)


def test_a_branch_that_ends_a_rung_still_drives_its_legs(plc):
    """The compiler drops the OR of the legs of a branch that ends a rung (nothing reads it) and a
    rung's opening `rc = True` that its first instruction overwrites: the legs' outputs, a nested
    branch's OR inside a leg and the next rung are as before."""
    tags = {n: "BOOL" for n in ("a", "b", "c", "o1", "o2", "o3", "o4")}
    ctl = plc(tags, ["XIC(a)[XIC(b)OTE(o1),XIO(b)[XIC(c),XIO(a)]OTE(o2)];", "[OTE(o3),XIC(c)OTE(o4)];"])
    for a, b, c in [(0, 0, 0), (1, 0, 0), (1, 1, 0), (1, 0, 1), (0, 1, 1), (1, 1, 1)]:
        scan_with(ctl, a=a, b=b, c=c)
        assert [ctl.read(n) for n in ("o1", "o2", "o3", "o4")] == [a and b, int(a and not b and c), 1, c]


def test_dead_rung_stores():
    from softplc.compile.compiler import _drop_dead_rung_stores as drop

    assert drop(["# rung 0", "rc = True", "rc = B[1]", "_b0 = rc", "B[2] = rc", "_o0 = rc", "rc = _b0", "B[3] = rc", "_o0 = _o0 or rc", "rc = _o0"]) == [
        "# rung 0", "rc = B[1]", "_b0 = rc", "B[2] = rc", "rc = _b0", "B[3] = rc"]
    kept = ["# rung 0", "rc = True", "rc = rc and B[1]", "_b0 = rc", "_o0 = rc", "rc = _b0", "_o0 = _o0 or rc", "rc = _o0", "B[2] = rc"]
    assert drop(kept) == kept  # rc read by the first store; the branch's OR feeds an output


def test_rung_state_does_not_leak_between_rungs(plc):
    ctl = plc({"a": "BOOL", "o": "BOOL"}, ["XIC(a);", "OTE(o);"])
    scan_with(ctl, a=0)
    assert ctl.read("o") == 1  # each rung starts true
