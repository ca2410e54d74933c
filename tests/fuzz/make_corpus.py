#!/usr/bin/env python3
"""Writes the seed corpus of the fuzz targets (tests/fuzz/corpus/<target>/) from the
real-bus recordings (tests/data/real-n2k), the shipped board, mission and scenario files
and a few hand-made edge cases. Deterministic: running it again gives the same files.
The input layouts are the ones the targets' header comments describe.

Usage: tests/fuzz/make_corpus.py   (from anywhere; rewrites the corpus folders)
"""
import glob
import lzma
import os
import shutil
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
CORPUS = os.path.join(HERE, "corpus")

# Decoder indices of fuzz_n2k_decode.cpp, by PGN (the payload decoders apart).
DECODERS = {127250: 0, 127251: 1, 127258: 2, 127245: 3, 129025: 4, 129026: 5, 129283: 6,
            126993: 7, 60928: 8, 59904: 9, 59392: 10, 65400: 11, 65401: 12, 65402: 13,
            65403: 14, 65404: 15}
PRODUCT_INFO, HTC_PAYLOAD, HTC_MESSAGE = 16, 17, 18
FAST_PGNS = [127237, 126996, 126998, 126464]  # fuzz_fast_packet.cpp's kPgns order
OUR_CODE = 2046  # boards/*/board.toml manufacturer_code


def pgn_of(id29):
    pf = (id29 >> 16) & 0xFF
    dp = (id29 >> 24) & 1
    ps = (id29 >> 8) & 0xFF
    return (dp << 16) | (pf << 8) | (0 if pf < 240 else ps)


def frames(path):
    """(timestamp_us, id29, data) of every 29-bit frame line of a candump -L log."""
    out = []
    with lzma.open(path, "rt", errors="replace") as f:
        for line in f:
            parts = line.split()
            if len(parts) != 3 or "#" not in parts[2]:
                continue
            ident, _, hexdata = parts[2].partition("#")
            if len(ident) != 8 or len(hexdata) % 2 or len(hexdata) > 16:
                continue
            try:
                t = round(float(parts[0].strip("()")) * 1e6)
                out.append((t, int(ident, 16), bytes.fromhex(hexdata)))
            except ValueError:
                continue
    return out


def write(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def reassemble(fs, want_pgn):
    """Complete fast-packet payloads of one PGN: (source, payload) in order."""
    open_ = {}
    done = []
    for _, id29, d in fs:
        if pgn_of(id29) != want_pgn or len(d) < 1:
            continue
        src = id29 & 0xFF
        idx, seq = d[0] & 0x1F, d[0] >> 5
        if idx == 0 and len(d) >= 2:
            open_[src] = [seq, d[1], bytearray(d[2:8]), 1]
        elif src in open_ and open_[src][0] == seq and open_[src][3] == idx:
            open_[src][2] += d[1:8]
            open_[src][3] += 1
        else:
            open_.pop(src, None)
            continue
        o = open_.get(src)
        if o and len(o[2]) >= o[1]:
            done.append((src, bytes(o[2][:o[1]])))
            del open_[src]
    return done


def n2k_input(decoder, id29, data, control=0):
    prio, src, dst = (id29 >> 26) & 7, id29 & 0xFF, (id29 >> 8) & 0xFF
    body = bytes(data) + b"\xff" * (8 - len(data))
    return bytes([decoder, control, prio, src, dst, len(data)]) + body[:8]


def main():
    for target in ("candump", "n2k_decode", "fast_packet", "board", "mission", "scenario"):
        shutil.rmtree(os.path.join(CORPUS, target), ignore_errors=True)
    logs = sorted(glob.glob(os.path.join(ROOT, "tests/data/real-n2k/*.candump.log.xz")))

    # candump: 12-line chunks of every recording (its start and its middle).
    for path in logs:
        tag = os.path.basename(path).split(".")[0].replace("canboat-", "")
        with lzma.open(path, "rt", errors="replace") as f:
            lines = f.readlines()
        for k, at in enumerate((0, len(lines) // 2)):
            write("candump", f"{tag}-{k}", "".join(lines[at:at + 12]))
    edge = {
        "comment-and-blank": "# candump -L\n\n   (1.000000) can0 123#\n",
        "std-id-empty": "(0.000001) vcan0 123#\n",
        "remote": "(1700000000.000000) can0 09F11223#R\n",
        "fd": "(1700000000.000000) can0 09F11223##0112233\n",
        "crlf": "(1700000000.010000) can0 09F11223#01AE1EFF7FFF7FFD\r\n",
        "nul-in-line": "(1700000000.010000) can0 09F11223#01AE\x001EFF7FFF7FFD\n",
        "long-comment": "#" + "x" * 600 + " (1.000000) can0 09F10523#001500053FD1065C\n",
        "max-timestamp": "(18446744073709.551615) can0 1FFFFFFF#FFFFFFFFFFFFFFFF\n",
        "long-interface": "(1.000000) abcdefghijklmnop 09F11223#00\n",
        "no-newline": "(1.000000) can0 18EAFF23#00EE00",
    }
    for name, text in edge.items():
        write("candump", f"edge-{name}", text)

    # n2k_decode: up to 6 distinct real frames per decoder, reassembled payloads, ours.
    seen = {}
    allframes = [f for p in logs for f in frames(p)]
    for _, id29, d in allframes:
        dec = DECODERS.get(pgn_of(id29))
        if dec is None:
            continue
        key = (dec, d)
        n = sum(1 for k in seen if k[0] == dec)
        if key in seen or n >= 6:
            continue
        seen[key] = True
        write("n2k_decode", f"real-{pgn_of(id29)}-{n}", n2k_input(dec, id29, d))
    for n, (src, p) in enumerate(reassemble(allframes, 126996)[:4]):
        write("n2k_decode", f"real-126996-{n}", bytes([PRODUCT_INFO, 0, 6, src, 255, 8]) +
              b"\xff" * 8 + p)
    htc = reassemble(allframes, 127237)[:4]
    for n, (src, p) in enumerate(htc):
        write("n2k_decode", f"real-127237-{n}", bytes([HTC_PAYLOAD, 0, 2, src, 255, 8]) +
              b"\xff" * 8 + p)
        write("n2k_decode", f"real-127237-msg-{n}", bytes([HTC_MESSAGE, 0, 2, src, 255, 8]) +
              b"\xff" * 8 + p)
    header = struct.pack("<H", OUR_CODE | (3 << 11) | (4 << 13))
    for pgn in (65400, 65401, 65402, 65403, 65404):
        id29 = (3 << 26) | (pgn << 8) | 0x28
        write("n2k_decode", f"ours-{pgn}", n2k_input(DECODERS[pgn], id29,
                                                     header + bytes([1, 0x10, 0x27, 0, 0, 0])))

    # fast_packet: runs of real fast-packet frames as the target's 10-byte records.
    fast = [f for f in allframes if pgn_of(f[1]) in FAST_PGNS]
    for n in range(6):
        chunk = fast[n * len(fast) // 6:][:48]
        srcs = []
        out = bytearray([3, n])
        last = chunk[0][0] if chunk else 0
        for t, id29, d in chunk:
            src = id29 & 0xFF
            if src not in srcs:
                srcs.append(src)
            step = 0 if t - last < 500 else 1 if t - last < 10000 else 2 if t - last < 60000 else 3
            last = t
            control = (srcs.index(src) & 3) | (FAST_PGNS.index(pgn_of(id29)) << 2) | (step << 4)
            length = 0 if len(d) == 8 else 0x80 | len(d)
            out += bytes([control, length]) + d + b"\xff" * (8 - len(d))
        write("fast_packet", f"real-{n}", bytes(out))
    # One 223-byte message (32 frames) and one single-frame message, hand-made.
    out = bytearray([0, 5])
    payload = bytes(range(223))
    out += bytes([0x04, 0]) + bytes([0xA0, 223]) + payload[:6]
    for i in range(1, 32):
        out += bytes([0x04, 0]) + bytes([0xA0 | i]) + (payload[6 + 7 * (i - 1):] + b"\xff" * 7)[:7]
    write("fast_packet", "edge-223-bytes", bytes(out))
    write("fast_packet", "edge-single-frame", bytes([0, 0, 0x00, 0, 0x20, 3, 1, 2, 3, 0xff, 0xff, 0xff]))

    # Board, mission, scenario: the shipped files.
    for path in sorted(glob.glob(os.path.join(ROOT, "boards/*/board.toml"))):
        write("board", os.path.basename(os.path.dirname(path)), open(path, "rb").read())
    for path in sorted(glob.glob(os.path.join(ROOT, "boards/*/mission.toml"))):
        write("mission", os.path.basename(os.path.dirname(path)), open(path, "rb").read())
    scenarios = sorted(glob.glob(os.path.join(ROOT, "sim_host/scenarios/*.toml")))
    for path in scenarios:
        name = os.path.basename(path)[:-5]
        write("scenario", name, open(path, "rb").read())
    for path in scenarios[::4]:  # scenario files are missions too
        write("mission", "scenario-" + os.path.basename(path)[:-5], open(path, "rb").read())


if __name__ == "__main__":
    main()
