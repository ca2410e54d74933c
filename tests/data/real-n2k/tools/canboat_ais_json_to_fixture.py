#!/usr/bin/env python3
"""Flattens canboat analyzer JSON of the AIS PGNs into the fixture the C++ test reads.

Output, one line per decoded (reassembled) message:
    <recording> <candump line of its last frame> <pgn> <source> <Key>=<value> ...
<value> is the number exactly as canboat printed it (SI: rad, rad/s, m/s, m; degrees for
latitude/longitude), the numeric value of a lookup (enum) field, the raw number of a
DATE / TIME field, a string percent-encoded (every byte outside '!'..'~' and '%' as %XX,
so a value never holds a space; an empty string is %), or '-' when canboat shows the field
as not available (null). Reserved, spare and binary fields are dropped. Checks that
canboat decoded one message per first frame (frame index 0) it was given, per PGN.
"""
import collections
import json
import os
import sys

KEYS = {
    129038: ["Message ID", "Repeat Indicator", "User ID", "Longitude", "Latitude",
             "Position Accuracy", "RAIM", "Time Stamp", "COG", "SOG",
             "AIS Transceiver information", "Heading", "Rate of Turn", "Nav Status",
             "Special Maneuver Indicator", "Sequence ID"],
    129039: ["Message ID", "Repeat Indicator", "User ID", "Longitude", "Latitude",
             "Position Accuracy", "RAIM", "Time Stamp", "COG", "SOG",
             "AIS Transceiver information", "Heading", "Unit type", "Integrated Display", "DSC",
             "Band", "Can handle Msg 22", "AIS mode", "AIS communication state", "Sequence ID"],
    129794: ["Message ID", "Repeat Indicator", "User ID", "IMO number", "Callsign", "Name",
             "Type of ship", "Length", "Beam", "Position reference from Starboard",
             "Position reference from Bow", "ETA Date", "ETA Time", "Draft", "Destination",
             "AIS version indicator", "GNSS type", "DTE", "AIS Transceiver information",
             "Sequence ID"],
    129809: ["Message ID", "Repeat Indicator", "User ID", "Name", "AIS Transceiver information",
             "Sequence ID"],
    129810: ["Message ID", "Repeat Indicator", "User ID", "Type of ship", "Vendor ID", "Callsign",
             "Length", "Beam", "Position reference from Starboard", "Position reference from Bow",
             "Mothership User ID", "GNSS type", "AIS Transceiver information", "Sequence ID"],
}
STRINGS = {"Callsign", "Name", "Destination", "Vendor ID"}


def encode(s):
    out = []
    for b in s.encode("latin-1"):
        out.append(chr(b) if 0x21 <= b <= 0x7E and b != 0x25 else "%%%02X" % b)
    return "".join(out) or "%"


def text(key, v):
    if isinstance(v, dict):
        v = v.get("value")
    if v is None:
        return "-"
    if key in STRINGS:
        return encode(v)
    return str(v)


def main():
    version, tmp = sys.argv[1], sys.argv[2]
    out = sys.stdout
    out.write("# AIS PGNs decoded by canboat analyzer %s (github.com/canboat/canboat), see "
              "PROVENANCE.md\n" % version)
    out.write("# recording line-of-last-frame pgn source Key=value... ('-' = not available, "
              "strings percent-encoded)\n")
    for name in sorted(f[:-6] for f in os.listdir(tmp) if f.endswith(".plain")):
        want = collections.Counter()
        for line in open(os.path.join(tmp, name + ".plain")):
            p = line.strip().split(",")
            if int(p[6], 16) & 0x1F == 0:
                want[int(p[2])] += 1
        got = collections.Counter()
        for line in open(os.path.join(tmp, name + ".json"), encoding="latin-1"):
            m = json.loads(line, parse_float=str)
            if "pgn" not in m:
                continue  # the version header
            pgn = m["pgn"]
            got[pgn] += 1
            f = m["fields"]
            vals = " ".join("%s=%s" % (k.replace(" ", ""), text(k, f.get(k))) for k in KEYS[pgn])
            out.write("%s %s %d %d %s\n" % (name, m["timestamp"][1:], pgn, m["src"], vals))
        if want != got:
            sys.exit("%s: canboat decoded %s of %s" % (name, dict(got), dict(want)))


main()
