#!/usr/bin/env python3
"""Flattens canboat analyzer JSON (one message per line) into the fixture the C++ test reads.

Output, one line per decoded frame:
    <recording> <candump line> <pgn> <source> <Key>=<value> ...
<value> is the number exactly as canboat printed it (SI: rad, rad/s, m/s, degrees for
latitude/longitude), the numeric value of a lookup (enum) field, the day count of a DATE
field, or '-' when canboat shows the field as not available (null). Reserved fields are
dropped. Checks that canboat decoded every input frame (same count per PGN as its input).
"""
import collections
import json
import os
import sys

KEYS = {
    127245: ["Instance", "Direction Order", "Angle Order", "Position"],
    127250: ["SID", "Heading", "Deviation", "Variation", "Reference"],
    127251: ["SID", "Rate"],
    127258: ["SID", "Source", "Age of service", "Variation"],
    129025: ["Latitude", "Longitude"],
    129026: ["SID", "COG Reference", "COG", "SOG"],
}


def text(v):
    if v is None:
        return "-"
    if isinstance(v, dict):
        return text(v.get("value"))
    return str(v)


def main():
    version, tmp = sys.argv[1], sys.argv[2]
    out = sys.stdout
    out.write("# Decoded by canboat analyzer %s (github.com/canboat/canboat), see PROVENANCE.md\n"
              % version)
    out.write("# recording line pgn source Key=value... ('-' = not available)\n")
    for name in sorted(f[:-6] for f in os.listdir(tmp) if f.endswith(".plain")):
        want = collections.Counter(int(l.split(",")[2]) for l in open(os.path.join(tmp, name + ".plain")))
        got = collections.Counter()
        for line in open(os.path.join(tmp, name + ".json")):
            m = json.loads(line, parse_float=str)
            if "pgn" not in m:
                continue  # the version header
            pgn = m["pgn"]
            got[pgn] += 1
            f = m["fields"]
            vals = " ".join("%s=%s" % (k.replace(" ", ""), text(f.get(k))) for k in KEYS[pgn])
            out.write("%s %s %d %d %s\n" % (name, m["timestamp"][1:], pgn, m["src"], vals))
        if want != got:
            sys.exit("%s: canboat decoded %s of %s" % (name, dict(got), dict(want)))


main()
