#!/usr/bin/env python3
"""make_seeds.py -- write the hand-made seeds of the fuzz corpora (the
ones not copied from etc/ and tests/data): register maps, CSV imports,
control-socket request lines (parser and socket), Modbus reply streams and report inputs.
Standard library only.  Run from the source tree:
    python3 tests/fuzz/make_seeds.py
Seeds found by the fuzzer (crashes, and coverage kept by -merge=1) are
committed beside these and are not written here."""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
C = os.path.join(HERE, "corpus")


def put(target, name, data):
    d = os.path.join(C, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


# --- register maps: the one-device map of fuzz_modbus.c, and broken ones.
ONE = """[device a]
address = 127.0.0.1:1502
unit = 1
[channels]
stress_sp = a holding 0 float32_abcd MPa
ramp_sp   = a holding 2 float32_dcba MPa/min
flow_sp   = a holding 4 float32_badc mL/min
bpr_sp    = a holding 6 float32_cdab MPa
temp_sp   = a holding 8 i16 C scale=0.01
stir_sp   = a holding 9 u16 rpm scale=0.1
fines_sp  = a holding 10 u16 ppm scale=10
route_sp  = a holding 11 u16 0/1
stress    = a input 0 float32_abcd MPa stale
flow      = a input 2 float32_cdab mL/min stale
pump_vol  = a input 4 i32 mL scale=0.001
p_out     = a input 6 float32_badc kPa
p_in      = a input 8 float32_dcba kPa
dp        = a input 100 float32_abcd Pa stale
temp      = a input 102 i16 C scale=0.01
width_l   = a input 103 float32_cdab mm
width_r   = a input 105 float32_dcba mm
stir      = a input 107 u16 rpm scale=0.1
status    = a holding 120 u16 bits
"""
put("regmap", "one-device.ini", ONE)
put("regmap", "serial.ini", ONE.replace("address = 127.0.0.1:1502", "address = /dev/ttyUSB0\nbaud = 9600\nparity = E"))
put("regmap", "overlap.ini", ONE.replace("ramp_sp   = a holding 2", "ramp_sp   = a holding 1"))
put("regmap", "unmapped.ini", ONE.replace("status    = a holding 120 u16 bits\n", ""))
put("regmap", "bad-encoding.ini", ONE.replace("i32", "i64"))
put("regmap", "offset.ini", ONE.replace("scale=0.01", "scale=0.01 offset=-273.15"))

# --- CSV imports (recipe tick 1 s).
hdr = "t (s),stress (MPa),dp (kPa),flow (mL/min),temp (C),width_l (mm),width_r (mm),status\n"
rows = "".join("%d,%g,%g,200,26,%g,%g,32768\n" % (i, 3 + i * 0.01, 1.5 + i * 1e-3, 6.1, 6.1)
               for i in range(6))
put("csv", "good.csv", hdr + rows)
put("csv", "crlf.csv", (hdr + rows).replace("\n", "\r\n"))
put("csv", "quoted.csv", '"t [s]","dp [Pa]"\n0,1000\n1,\n2,1001\n')
put("csv", "fahrenheit.csv", "time (s),temp (F),p_in (psi)\n0,78.8,14.7\n1,79,14.8\n")
put("csv", "bad-channel.csv", "t (s),pressure (kPa)\n0,1\n")
put("csv", "no-unit.csv", "t (s),dp\n0,1\n")
put("csv", "bad-tick.csv", "t (s),dp (kPa)\n0,1\n5,1\n")
put("csv", "bad-number.csv", "t (s),dp (kPa)\n0,1e\n")
put("csv", "cells.csv", "t (s),dp (kPa)\n0,1,2\n")

# --- control socket: request lines, one or many per input.
lines = [
    '{"cmd":"status"}', '{"cmd":"watch"}', '{"cmd":"pause"}', '{"cmd":"resume"}',
    '{"cmd":"abort","reason":"operator"}', '{"cmd":"tests"}', '{"cmd":"report","test":1,"format":"json"}',
    '{"cmd":"start","recipe":"etc/recipes/baseline-3-27.ini","name":"x"}',
    '{"cmd":1}', '[1,2]', '{"cmd":"status","cmd":"abort"}', '{"cmd":"\\u0000x"}', 'not json',
]
for i, l in enumerate(lines):
    put("ctl", "line-%02d" % i, l + "\n")
put("ctl", "many", "\n".join(lines) + "\n")
put("ctl", "no-newline", '{"cmd":"status"}')
put("ctl", "exact-4096", '{"cmd":"status","pad":"' + "x" * (4096 - 26) + '"}\n')
put("ctl", "over-4096", '{"cmd":"status","pad":"' + "x" * 4200 + '"}\n{"cmd":"status"}\n')
# The same through the socket (fuzz_ctl_socket.c: byte 0 is the mode; 0
# sends the rest as it is, 'P' pads the first line to the limit, 'L' past
# it).
for f in os.listdir(os.path.join(C, "ctl")):
    with open(os.path.join(C, "ctl", f), "rb") as fp:
        put("ctl_socket", f, b"\0" + fp.read())
put("ctl_socket", "P-exact-limit", 'P{"cmd":"status"}\n{"cmd":"watch"}\n')
put("ctl_socket", "L-over-limit", 'L{"cmd":"status"}\n{"cmd":"status"}\n')

# --- Modbus reply streams (fuzz_modbus.c: byte 0 = map and stale bit).
def mbap(tid, unit, pdu):
    return struct.pack(">HHHB", tid, 0, len(pdu) + 1, unit) + pdu


def read_reply(tid, unit, fc, regs):
    return mbap(tid, unit, struct.pack(">BB", fc, 2 * len(regs)) + b"".join(struct.pack(">H", r) for r in regs))


def f32(v, order="abcd"):
    b = struct.pack(">f", v)
    m = {"abcd": b, "dcba": b[::-1], "badc": b[1::-1] + b[3:1:-1], "cdab": b[2:] + b[:2]}[order]
    return list(struct.unpack(">HH", m))


# One device: blocks holding 0..11, holding 120, input 0..9, input 100..107.
def one_frame(tid0):
    hold = f32(3.0) + f32(0.7, "dcba") + f32(200, "badc") + f32(0.1, "cdab") + [2600, 0, 0, 0]
    inp = f32(3.0) + f32(200, "cdab") + [0, 1000] + f32(101.3, "badc") + f32(102.8, "dcba")
    inp2 = f32(1500.0) + [2600] + f32(6.1, "cdab") + f32(6.1, "dcba") + [0]
    return (read_reply(tid0, 1, 3, hold) + read_reply(tid0 + 1, 1, 3, [0x8000]) +
            read_reply(tid0 + 2, 1, 4, inp) + read_reply(tid0 + 3, 1, 4, inp2))


s = b""
tid = 1
for _ in range(3):
    s += one_frame(tid)
    tid += 4
s += mbap(tid, 1, struct.pack(">BHH", 0x10, 0, 2))       # stress_sp written
s += mbap(tid + 1, 1, struct.pack(">BHH", 0x06, 8, 2685))  # temp_sp written
tid += 2
for _ in range(3):
    s += one_frame(tid)
    tid += 4
put("modbus", "one-device-good", b"\x01" + s)
put("modbus", "one-device-stale", b"\x03" + s)
put("modbus", "exception", b"\x01" + mbap(1, 1, b"\x83\x02") + mbap(2, 1, b"\x83\x04"))
put("modbus", "short", b"\x01" + read_reply(1, 1, 3, [1, 2, 3]))
put("modbus", "bad-tid", b"\x01" + read_reply(7, 1, 3, [0] * 12))
put("modbus", "nan-sentinels", b"\x01" + read_reply(1, 1, 3, [0x7fc0, 0] * 4 + [0x8000, 0xffff, 0xffff, 0xffff]) +
    read_reply(2, 1, 3, [0xffff]) + read_reply(3, 1, 4, [0x7f80, 0, 0, 0x7f80, 0x8000, 0, 0xff80, 0, 0, 0x7f80]))
# Six devices (etc/registers.ini): each gets the same stream; unit 1's
# first reply (jack holding 0..3).
put("modbus", "six-devices", b"\x00" + read_reply(1, 1, 3, f32(3.0) + f32(0.7)) + read_reply(2, 1, 4, f32(3.0)))
put("modbus", "empty", b"\x00")


# --- report inputs (fuzz_report.c's decoder: strings are a length byte then
# bytes; 0xfe: two length bytes; 0xff: NULL).
def st(b):
    if isinstance(b, str):
        b = b.encode()
    if len(b) < 0xfe:
        return bytes([len(b)]) + b
    return b"\xfe" + struct.pack(">H", len(b)) + b


def d(x):
    return struct.pack(">d", x)


def report_seed(name, recipe, stages, results, events, frames, status):
    b = st(name) + st("op \"quoted\"") + st("sample\\1") + st("etc/recipes/x.ini") + st(recipe)
    b += st("[rig]\nbackend = sim\n") + st("sim") + st("etc/scenes/paper.ini") + st("20/40 ceramic")
    b += st("2 wt% KCl brine") + struct.pack(">II", 0, 42) + d(1.0) + d(0.1) + d(0.05) + d(0.1)
    b += bytes([len(stages)])
    for idx, vals, stt in stages:
        b += bytes([idx]) + b"".join(d(v) for v in vals) + bytes([stt])
    b += bytes([len(results)])
    for idx, method, vs, n, flags, vals in results:
        b += bytes([idx]) + st(method) + st(vs) + struct.pack(">I", n + 1000) + bytes([flags])
        b += b"".join(d(v) for v in vals)
    b += bytes([len(events)])
    for t, lv, kind, msg in events:
        b += d(t) + bytes([lv]) + st(kind) + st(msg)
    b += bytes([len(frames)])
    for fr in frames:
        b += b"".join(d(v) for v in fr)
    b += st("done") + bytes([status])
    return b


nan, inf = float("nan"), float("inf")
res = [0.0, 1800.0, 3e6, 299.15, 3.33e-6, 1500.0, 2.0, 8.9e-4, 6.1e-3, 6.1e-3, 6.1e-3,
       1.2e-13, 2e-11, 2.5, 3.0, 1e-4, 3600.0]
put("report", "normal", report_seed("Baseline 20/40", "[test]\nname = x\n",
                                    [(0, [3e6, 3.33e-6, 0, 0, 600, 1200, 1800], 1),
                                     (1, [9e6, 3.33e-6, 0, 1800, 2400, nan, nan], 0)],
                                    [(0, "darcy-1", "auto", 600, 0, res)],
                                    [(0.0, 0, "state", "started"), (nan, 2, "upload", "failed: \"x\"\n")],
                                    [[0.0] * 19, [nan] * 19], 1))
put("report", "escapes", report_seed("q\"b\\s/\x01\x1f\x7f\xc3\xa9\xe2\x82\xac", "a,b\r\n\"c\"\t\\",
                                     [(3, [nan] * 7, 2)],
                                     [(3, "m,\"x\"", "a\nb", 0, 31, [inf, -inf, nan, -0.0, 5e-324, 1e308] + res[6:]),
                                      (7, "", "", 5, 2, res)],
                                     [(inf, 1, "k\"", "\\u0000 \x02")], [[inf, -inf, 5e-324] + [1e308] * 16], 4))
put("report", "latin1", report_seed(b"\xb0C \xe9t\xe9 \xff\xfe", b"temp = 26 \xb0C\n\xed\xa0\x80", [], [],
                                    [(1.0, 0, b"\xc0\xaf", b"\xf4\x90\x80\x80")], [], 0))
print("seeds written under", C)
