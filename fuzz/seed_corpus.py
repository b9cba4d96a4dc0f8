#!/usr/bin/env python3
"""Seeds fuzz/corpus/<target>/ with small inputs cut from data/ and from what mbemu itself writes.

Run once (tools/fuzz.sh does when a corpus folder is empty); the committed corpus is then the
minimised result of fuzzing (-merge=1). Usage: fuzz/seed_corpus.py BUILD_DIR (with build/mbemu).
Recordings are cut into one datagram per seed (offsets and sizes from `mbemu decode --json`) of at
most 16 KiB (the real samples' 50 KiB #MRZ is left out; simulated pings of 8 beams stand in),
logs into one line per seed (first of each sentence kind) or short runs of lines.
"""
import hashlib
import json
import pathlib
import struct
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
CORPUS = ROOT / "fuzz" / "corpus"


def put(target, data):
    d = CORPUS / target
    d.mkdir(parents=True, exist_ok=True)
    (d / hashlib.sha1(data).hexdigest()).write_bytes(data)


def datagrams(mbemu, path):
    """(offset, size) of every datagram of a recording, by mbemu's own decoder."""
    out = subprocess.run([mbemu, "decode", "--json", str(path)], check=True, capture_output=True,
                         text=True).stdout
    return [(j["offset"], j["size"]) for j in map(json.loads, out.splitlines()) if "offset" in j]


def seed_recording(mbemu, target, path, max_bytes=16384):
    data = pathlib.Path(path).read_bytes()
    kinds = set()
    for off, size in datagrams(mbemu, path):
        piece = data[off:off + size]
        # One seed per datagram type (kmall "#MRZ", .all type byte after STX, 7k record type).
        kind = {"kmall": piece[4:8], "all": piece[5:6], "s7k": piece[32:36]}[target]
        key = (kind, size > 4096)
        if 0 < size <= max_bytes and key not in kinds:
            kinds.add(key)
            put(target, piece)


def network_frame(record, seq=0, total_packets=1, total_size=None):
    # 7k network frame (DFD Table 6): 36 bytes, then the data.
    total = len(record) if total_size is None else total_size
    return struct.pack("<HHIHHIIIIHHI", 5, 36, total_packets, 1, 7, 36 + len(record), total, seq,
                       0, 0, 0, 7125) + record


def main():
    build = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "build")
    mbemu = str(build / "mbemu")
    data = ROOT / "data"
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        sample = data / "vendor" / "em2040_MRZ_versionH.kmall"
        # Our own recordings of a short simulated line (every datagram kind mbemu writes).
        # 8 beams a swath, so that the pings stay small seeds.
        config = tmp / "sim.yaml"
        config.write_text((ROOT / "config" / "sim-example.yaml").read_text().replace(
            "# beams_per_swath: 256", "beams_per_swath: 8"))
        subprocess.run([mbemu, "simulate", "--config", str(config),
                        "--nav", "plan:59.45,10.48;59.4502,10.48", "--terrain",
                        "synthetic:rough:50:2", "--out", str(tmp / "sim"), "--pings", "2",
                        "--formats", "kmall,all,s7k"], check=True, capture_output=True)
        for f in ["em2040_MRZ_versionH.kmall", "em2040_MRZ_versionF.kmall"]:
            seed_recording(mbemu, "kmall", data / "vendor" / f)
        seed_recording(mbemu, "kmall", tmp / "sim" / "line.kmall")
        seed_recording(mbemu, "all", data / "vendor" / "em120_nbp1403_filtered.all")
        seed_recording(mbemu, "all", tmp / "sim" / "line.all")
        subprocess.run([mbemu, "convert", str(sample), str(tmp / "h.s7k")], check=True,
                       capture_output=True)
        seed_recording(mbemu, "s7k", tmp / "h.s7k")
        seed_recording(mbemu, "s7k", tmp / "sim" / "line.s7k")
        # 7k network frames around small records: a stream (mode byte 0xFE: chunks of 128) and
        # datagrams (mode byte 0x01, each with a 2-byte length), one record in two fragments.
        s7k = (tmp / "sim" / "line.s7k").read_bytes()
        records = [s7k[o:o + n] for o, n in datagrams(mbemu, tmp / "sim" / "line.s7k") if n <= 2048][:4]
        stream = b"".join(network_frame(r) for r in records)
        put("s7k_frames", b"\xfe" + stream)
        if records:
            r = records[0]
            half = len(r) // 2
            parts = [network_frame(r[:half], 0, 2, len(r)), network_frame(r[half:], 1, 2, len(r))]
            put("s7k_frames", b"\x01" + b"".join(struct.pack("<H", len(p)) + p for p in parts))
        # Navigation: mbemu navgen's output for each attitude format, and the real logs.
        logs = [data / "navlogs" / n for n in ["rst39.log", "saab-r4.log", "polarx2.log",
                                               "bundg_zeus_9.log", "NBP1406_s330-2014-08-01",
                                               "NBP1406_gyr1-2014-08-01"]]
        for fmt in ["psxn23", "tss1", "em3000"]:
            out = tmp / ("nav_" + fmt)
            subprocess.run([mbemu, "navgen", "--duration-s", "2", "--attitude", fmt, "--start",
                            "2026-01-01T00:00:00Z", "--out", str(out)], check=True,
                           capture_output=True)
            logs.append(out)
        for log in logs:
            raw = log.read_bytes()
            head = raw[:2048]
            put("nav_lexer", b"\x3f" + head)
            put("nav_decoder", b"\x02" + head)
            seen = set()
            for line in raw.split(b"\n")[:2000]:
                line = line.rstrip(b"\r")
                start = min((line.find(c) for c in (b"$", b"!", b":") if line.find(c) >= 0),
                            default=-1)
                if start < 0:
                    continue
                sentence = line[start:]
                tag = sentence.split(b",")[0][:12] if sentence[:1] != b":" else b":"
                if tag in seen:
                    continue
                seen.add(tag)
                if sentence[:1] == b":":
                    put("attitude_binary", sentence)
                else:
                    put("nmea_sentence", sentence)
        # EM3000 and KM binary frames (formats: EM Attitude 3000 is 10 bytes; #KMB v1 is 132).
        put("attitude_binary", bytes([0x90, 0x90]) + struct.pack("<hhhH", 150, -220, 12, 9000))
        kmb = bytearray(132)
        kmb[0:4] = b"#KMB"
        kmb[4:8] = struct.pack("<HH", 132, 1)
        put("attitude_binary", bytes(kmb))
    # Configuration and profiles shipped with the repository.
    for y in list((ROOT / "config").glob("*.yaml")) + list((ROOT / "tests" / "daemon").glob("*.yaml")):
        put("config_yaml", y.read_bytes()[:16384])
    for p in sorted((ROOT / "config" / "svp").glob("*.csv")):
        put("svp_file", b"\x00" + p.read_bytes()[:4096])
    put("svp_file", b"\x01( SoundVelocity 1.0 0 201201011200 59.0 10.0 -1 0 0 MBEMU 0 3 )\n"
        b"0.0 1480.0\n10.0 1482.5\n100.0 1490.0\n")
    put("svp_file", b"\x02[SVP_VERSION_2]\nfuzz.svp\nSection 2012-001 12:00:00 59:00:00 10:00:00\n"
        b"0.0 1480.0\n10.0 1482.5\n100.0 1490.0\n")
    # Modbus PDUs: read holding, write single coil / register, write multiple coils / registers.
    for pdu in [b"\x03\x00\x00\x00\x08", b"\x05\x00\x00\xff\x00", b"\x06\x00\x01\x00\x02",
                b"\x0f\x00\x00\x00\x03\x01\x05", b"\x10\x00\x00\x00\x02\x04\x00\x01\x00\x02",
                b"\x04\x00\x00\x00\x13"]:
        put("modbus_pdu", pdu)


if __name__ == "__main__":
    main()
