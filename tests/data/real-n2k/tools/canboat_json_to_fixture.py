#!/usr/bin/env python3
"""Flattens canboat analyzer JSON (one message per line) into a fixture the C++ tests read.

Usage: canboat_json_to_fixture.py KIND VERSION DIR
  KIND     frames | ais | product (which PGNs, see FIXTURES)
  VERSION  the analyzer's version and commit, written into the header
  DIR      holds <recording>.plain (canboat's input) and <recording>.json (its output)

Output, one line per decoded message:
    <recording> <candump line> <pgn> <source> <Key>=<value> ...
The candump line is that of the message's frame, or of the last frame of a fast packet.
<value> is the number exactly as canboat printed it (SI: rad, rad/s, m/s, m; degrees for
latitude/longitude; the NMEA 2000 version in its units, 2.100 = version 2.1), the numeric
value of a lookup (enum) field, the raw number of a DATE / TIME field, a string
percent-encoded (every byte outside '!'..'~' and '%' as %XX, so a value never holds a
space; an empty string is %), or '-' when canboat shows the field as not available (null).
Key names lose their spaces and '#'. Fields not listed (reserved, spare, binary) are
dropped. Checks that canboat decoded every message it was given, per PGN: one per frame of
a single-frame PGN, one per first frame (frame index 0) of a fast packet.
"""
import collections
import json
import os
import sys

FIXTURES = {
    "frames": {
        "title": "Decoded",
        "what": "recording line pgn source Key=value... ('-' = not available)",
        "fast_packet": False,
        "encoding": "utf-8",
        "strings": set(),
        "keys": {
            127245: ["Instance", "Direction Order", "Angle Order", "Position"],
            127250: ["SID", "Heading", "Deviation", "Variation", "Reference"],
            127251: ["SID", "Rate"],
            127258: ["SID", "Source", "Age of service", "Variation"],
            129025: ["Latitude", "Longitude"],
            129026: ["SID", "COG Reference", "COG", "SOG"],
        },
    },
    "ais": {
        "title": "AIS PGNs decoded",
        "what": "recording line-of-last-frame pgn source Key=value... ('-' = not available, "
                "strings percent-encoded)",
        "fast_packet": True,
        # AIS strings are 6-bit ASCII; canboat's bytes are kept as they are.
        "encoding": "latin-1",
        "strings": {"Callsign", "Name", "Destination", "Vendor ID"},
        "keys": {
            129038: ["Message ID", "Repeat Indicator", "User ID", "Longitude", "Latitude",
                     "Position Accuracy", "RAIM", "Time Stamp", "COG", "SOG",
                     "AIS Transceiver information", "Heading", "Rate of Turn", "Nav Status",
                     "Special Maneuver Indicator", "Sequence ID"],
            129039: ["Message ID", "Repeat Indicator", "User ID", "Longitude", "Latitude",
                     "Position Accuracy", "RAIM", "Time Stamp", "COG", "SOG",
                     "AIS Transceiver information", "Heading", "Unit type",
                     "Integrated Display", "DSC", "Band", "Can handle Msg 22", "AIS mode",
                     "AIS communication state", "Sequence ID"],
            129794: ["Message ID", "Repeat Indicator", "User ID", "IMO number", "Callsign",
                     "Name", "Type of ship", "Length", "Beam",
                     "Position reference from Starboard", "Position reference from Bow",
                     "ETA Date", "ETA Time", "Draft", "Destination", "AIS version indicator",
                     "GNSS type", "DTE", "AIS Transceiver information", "Sequence ID"],
            129809: ["Message ID", "Repeat Indicator", "User ID", "Name",
                     "AIS Transceiver information", "Sequence ID"],
            129810: ["Message ID", "Repeat Indicator", "User ID", "Type of ship", "Vendor ID",
                     "Callsign", "Length", "Beam", "Position reference from Starboard",
                     "Position reference from Bow", "Mothership User ID", "GNSS type",
                     "AIS Transceiver information", "Sequence ID"],
        },
    },
    "product": {
        "title": "126996 / 126998 decoded",
        "what": "recording line-of-last-frame pgn source Key=value... ('-' = not available, "
                "strings percent-encoded)",
        "fast_packet": True,
        "encoding": "utf-8",
        "strings": {"Model ID", "Software Version Code", "Model Version", "Model Serial Code",
                    "Installation Description #1", "Installation Description #2",
                    "Manufacturer Information"},
        "keys": {
            126996: ["NMEA 2000 Version", "Product Code", "Model ID", "Software Version Code",
                     "Model Version", "Model Serial Code", "Certification Level",
                     "Load Equivalency"],
            126998: ["Installation Description #1", "Installation Description #2",
                     "Manufacturer Information"],
        },
    },
}


def encode(s, encoding):
    out = []
    for b in s.encode(encoding):
        out.append(chr(b) if 0x21 <= b <= 0x7E and b != 0x25 else "%%%02X" % b)
    return "".join(out) or "%"


def text(fx, key, v):
    if isinstance(v, dict):
        v = v.get("value")
    if v is None:
        return "-"
    if key in fx["strings"]:
        return encode(v, fx["encoding"])
    return str(v)


def expected(fx, plain):
    """Messages per PGN canboat must decode from the PLAIN input lines."""
    want = collections.Counter()
    for line in open(plain):
        p = line.strip().split(",")
        # A fast packet's first frame has frame index 0 in the low 5 bits of its first byte.
        if not fx["fast_packet"] or int(p[6], 16) & 0x1F == 0:
            want[int(p[2])] += 1
    return want


def main():
    if len(sys.argv) != 4 or sys.argv[1] not in FIXTURES:
        sys.exit("usage: canboat_json_to_fixture.py {%s} VERSION DIR" % "|".join(FIXTURES))
    fx, version, tmp = FIXTURES[sys.argv[1]], sys.argv[2], sys.argv[3]
    out = sys.stdout
    out.write("# %s by canboat analyzer %s (github.com/canboat/canboat), see PROVENANCE.md\n"
              % (fx["title"], version))
    out.write("# %s\n" % fx["what"])
    for name in sorted(f[:-6] for f in os.listdir(tmp) if f.endswith(".plain")):
        want = expected(fx, os.path.join(tmp, name + ".plain"))
        got = collections.Counter()
        for line in open(os.path.join(tmp, name + ".json"), encoding=fx["encoding"]):
            m = json.loads(line, parse_float=str)
            if "pgn" not in m:
                continue  # the version header
            pgn = m["pgn"]
            got[pgn] += 1
            f = m["fields"]
            vals = " ".join("%s=%s" % (k.replace(" ", "").replace("#", ""),
                                       text(fx, k, f.get(k)))
                            for k in fx["keys"][pgn])
            out.write("%s %s %d %d %s\n" % (name, m["timestamp"][1:], pgn, m["src"], vals))
        if want != got:
            sys.exit("%s: canboat decoded %s of %s" % (name, dict(got), dict(want)))


main()
