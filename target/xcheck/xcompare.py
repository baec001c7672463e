#!/usr/bin/env python3
"""Compares `tg8a selftest --json` with the cross-check image's output for the same unit.

    xcompare.py TARGET_OUTPUT TOOL_JSON

TARGET_OUTPUT holds the image's S/V/M/H lines (target/xcheck/xcheck.h). The JSON is searched for
what it exposes, at any depth, under the names of the library's result fields:
  - the serialised record: a string of 760 (version 2; 648 for version 1) hex digits starting
    with the magic "54385354"
    ("T8ST"): compared byte for byte;
  - passed (bool or 0/1), or verdict "pass"/"fail";
  - failed / checked: an integer of check bits, or a list of check names;
  - bias bias_std arw arw_lo arw_hi arw_tau bias_instability temp_min temp_max temp_mean
    duration_s invalid_fraction (numbers, or objects with a "value"), n_samples n_valid
    n_invalid n_warmup n_temp (integers).
Prints one line "ok: compared ..." (exit 0) or "differs: ..." lines (exit 1). Doubles must agree
to 1e-12 relative: the image prints exact bits, the JSON decimal digits (%.17g round-trips, a
shorter format costs up to 1e-12 with 13 significant digits).
"""

import json
import struct
import sys

CHECKS = ["duration", "bias", "arw", "bias_instability", "temperature", "invalid", "saturation",
          "frame_errors"]
DOUBLES = ["bias", "bias_std", "arw", "arw_lo", "arw_hi", "arw_tau", "bias_instability",
           "temp_min", "temp_max", "temp_mean", "duration_s", "invalid_fraction"]
INTS = ["n_samples", "n_valid", "n_invalid", "n_warmup", "n_temp"]
RTOL = 1e-12


def target_fields(path):
    out = {}
    for line in open(path, encoding="ascii"):
        f = line.split()
        if not f:
            continue
        if f[0] == "V":
            out["passed"] = f[1] == "1"
            out["checked"] = int(f[3], 16)
            out["failed"] = int(f[4], 16)
        elif f[0] == "M":
            vals = [struct.unpack("<d", struct.pack("<Q", int(x, 16)))[0] for x in f[1:13]]
            out.update(zip(DOUBLES, vals))
            out.update(zip(INTS, [int(x) for x in f[13:18]]))
        elif f[0] == "H":
            out["record"] = f[1]
    return out


def walk(obj, found, path=""):
    """First occurrence of every interesting key, and any record-like hex string."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            key = k.lower()
            if key not in found:
                found[key] = v
            walk(v, found, path + "." + k)
    elif isinstance(obj, list):
        for v in obj:
            walk(v, found, path)
    elif isinstance(obj, str):
        s = obj.lower()
        if len(s) in (648, 760) and s.startswith("54385354") and all(c in "0123456789abcdef" for c in s):
            found.setdefault("__record__", s)


def as_bits(v):
    """Check bits from an integer, a hex string or a list of names."""
    if isinstance(v, bool):
        return None
    if isinstance(v, int):
        return v
    if isinstance(v, str):
        try:
            return int(v, 0)
        except ValueError:
            return None
    if isinstance(v, list) and all(isinstance(x, str) for x in v):
        bits = 0
        for name in v:
            if name.lower() not in CHECKS:
                return None
            bits |= 1 << CHECKS.index(name.lower())
        return bits
    return None


def as_number(v):
    if isinstance(v, dict) and "value" in v:
        v = v["value"]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    return float(v)


def main(argv):
    if len(argv) != 2:
        print("usage: xcompare.py TARGET_OUTPUT TOOL_JSON", file=sys.stderr)
        return 2
    t = target_fields(argv[0])
    try:
        with open(argv[1], encoding="utf-8") as f:
            j = json.load(f)
    except (OSError, ValueError) as e:
        print("differs: the tool's --json output is not JSON: %s" % e)
        return 1
    found = {}
    walk(j, found)
    compared, bad = [], []
    rec = found.get("__record__")
    if rec is not None:
        compared.append("record bytes")
        if rec != t["record"]:
            bad.append("record: tool %s..., target %s..." % (rec[:40], t["record"][:40]))
    passed = found.get("passed")
    if passed is None and isinstance(found.get("verdict"), str):
        passed = found["verdict"].lower() in ("pass", "passed", "ok")
    if isinstance(passed, (bool, int)):
        compared.append("passed")
        if bool(passed) != t["passed"]:
            bad.append("passed: tool %s, target %s" % (passed, t["passed"]))
    for key in ("failed", "checked"):
        bits = as_bits(found.get(key)) if key in found else None
        if bits is not None:
            compared.append(key + " bits")
            if bits != t[key]:
                bad.append("%s: tool 0x%x, target 0x%x" % (key, bits, t[key]))
    for key in DOUBLES:
        v = as_number(found.get(key)) if key in found else None
        if v is not None:
            compared.append(key)
            e = t[key]
            if not (v == e or (v != v and e != e) or abs(v - e) <= RTOL * abs(e)):
                bad.append("%s: tool %.17g, target %.17g" % (key, v, e))
    for key in INTS:
        v = found.get(key)
        if isinstance(v, int) and not isinstance(v, bool):
            compared.append(key)
            if v != t[key]:
                bad.append("%s: tool %d, target %d" % (key, v, t[key]))
    if bad:
        for b in bad:
            print("differs: " + b)
        return 1
    print("ok: compared " + (", ".join(compared) if compared else "nothing beyond the exit status"
                             " (the JSON exposes none of the result fields)"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
