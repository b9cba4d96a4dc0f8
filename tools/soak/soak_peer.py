#!/usr/bin/env python3
"""The soak run's companion to mbemud (tools/soak.sh, docs/reliability.md "Soak"), stdlib only.

For --duration-s seconds, on 127.0.0.1 only:
  * drains the KMALL and .all UDP outputs (counts datagrams and bytes);
  * polls the Modbus input registers every --poll-s seconds on one connection and records the
    daemon's counters (CSV) and each reply's latency;
  * sends hostile input at a steady trickle (--hostile-hz items per second, round robin over the
    navigation UDP port, the SVP UDP port, the 7k TCP port and the Modbus TCP port): random bytes,
    NMEA with bad checksums, truncated and overlong sentences, nonsense profiles, mutated copies of
    a real 7k subscription request (--s7k-request, from `mbemu s7k-client --request-out`), illegal
    Modbus requests (quantities beyond the limits, a function code alone, unknown functions, FC 23
    with an illegal read half, a wrong protocol id, half frames).
None of the hostile Modbus requests may change a control: the FC 23 among them would write a
rate limit of 0.01 Hz if the server applied its write half, which the ping count would show.
Writes a JSON summary to --summary-out. Every loop is bounded by the duration.
"""
import argparse
import json
import os
import random
import socket
import struct
import threading
import time

LOCAL = "127.0.0.1"


def nmea(body):
    ck = 0
    for ch in body.encode():
        ck ^= ch
    return "$%s*%02X\r\n" % (body, ck)


class Sink(threading.Thread):
    """Drains one UDP port until the deadline."""

    def __init__(self, port, deadline):
        super().__init__(daemon=True)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
        self.sock.bind((LOCAL, port))
        self.sock.settimeout(0.5)
        self.deadline = deadline
        self.datagrams = 0
        self.bytes = 0

    def run(self):
        while time.monotonic() < self.deadline:
            try:
                data = self.sock.recv(1 << 16)
            except socket.timeout:
                continue
            except OSError:
                break
            self.datagrams += 1
            self.bytes += len(data)


def read_exact(sock, n):
    b = b""
    while len(b) < n:  # bounded by the socket timeout: each pass gets bytes or raises/returns
        chunk = sock.recv(n - len(b))
        if not chunk:
            return None
        b += chunk
    return b


def mbap(tid, pdu, protocol=0, unit=1):
    return struct.pack(">HHHB", tid & 0xFFFF, protocol, len(pdu) + 1, unit) + pdu


class ModbusPoller(threading.Thread):
    """Reads the 19 status input registers every period; records counters and latencies."""

    def __init__(self, port, period_s, deadline, csv_path):
        super().__init__(daemon=True)
        self.port, self.period_s, self.deadline, self.csv_path = port, period_s, deadline, csv_path
        self.ok = 0
        self.failed = 0
        self.max_latency_s = 0.0
        self.last = None

    def connect(self):
        s = socket.create_connection((LOCAL, self.port), timeout=2.0)
        s.settimeout(2.0)
        return s

    def run(self):
        sock = None
        tid = 0
        t0 = time.monotonic()
        with open(self.csv_path, "w") as out:
            out.write("t_s,ping_count,ping_rate_hz,missed_pings,input_rejected,output_dropped,"
                      "control_rejected,s7k_clients,latency_s\n")
            while time.monotonic() < self.deadline:
                time.sleep(self.period_s)
                if time.monotonic() >= self.deadline:  # mbemud may be stopping by now
                    break
                tid += 1
                try:
                    if sock is None:
                        sock = self.connect()
                    sent = time.monotonic()
                    sock.sendall(mbap(tid, struct.pack(">BHH", 4, 0, 19)))
                    head = read_exact(sock, 7)
                    body = read_exact(sock, struct.unpack(">H", head[4:6])[0] - 1) if head else None
                    latency = time.monotonic() - sent
                    if body is None or body[0] != 4 or len(body) != 2 + 38:
                        raise OSError("bad reply")
                except (OSError, TypeError, struct.error):
                    if self.ok > 0:  # before the first answer mbemud may still be starting
                        self.failed += 1
                    if sock is not None:
                        sock.close()
                    sock = None
                    continue
                r = struct.unpack(">19H", body[2:])
                u32 = lambda i: (r[i] << 16) | r[i + 1]
                self.last = {"ping_count": u32(0), "ping_rate_hz": r[2] / 100.0,
                             "missed_pings": u32(9), "input_rejected": u32(11),
                             "output_dropped": u32(13), "control_rejected": u32(15),
                             "s7k_clients": r[17]}
                self.ok += 1
                self.max_latency_s = max(self.max_latency_s, latency)
                out.write("%.1f,%d,%.2f,%d,%d,%d,%d,%d,%.4f\n" % (
                    time.monotonic() - t0, u32(0), r[2] / 100.0, u32(9), u32(11), u32(13),
                    u32(15), r[17], latency))
                out.flush()
        if sock is not None:
            sock.close()


class Hostile(threading.Thread):
    """One bad item per 1/rate seconds, round robin over the daemon's input ports."""

    def __init__(self, args, deadline):
        super().__init__(daemon=True)
        self.args, self.deadline = args, deadline
        self.rng = random.Random(args.seed)
        self.sent = {"nav": 0, "svp": 0, "s7k": 0, "modbus": 0, "kctrl": 0}
        self.modbus_answered = 0
        self.modbus_closed = 0
        self.s7k_request = b""
        if args.s7k_request and os.path.exists(args.s7k_request):
            with open(args.s7k_request, "rb") as f:
                self.s7k_request = f.read()
        self.udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)

    def junk(self, lo=1, hi=300):
        return bytes(self.rng.getrandbits(8) for _ in range(self.rng.randint(lo, hi)))

    def nav_item(self):
        t = time.strftime("%H%M%S.00", time.gmtime())
        good = nmea("GPGGA,%s,6518.4990,N,16824.4706,W,1,12,0.8,0.0,M,0.0,M,," % t)
        kind = self.rng.randrange(6)
        if kind == 0:
            return self.junk()
        if kind == 1:  # checksum off by one
            return (good[:-4] + ("%02X" % ((int(good[-4:-2], 16) + 1) & 0xFF)) + "\r\n").encode()
        if kind == 2:
            return good[: self.rng.randint(1, len(good) - 3)].encode() + b"\r\n"
        if kind == 3:
            return ("$GPGGA," + "A" * 2000 + "\r\n").encode()
        if kind == 4:  # well framed, nonsense fields
            return nmea("GPGGA,%s,99xx.0,Q,,W,9,,,,M,,M,," % t).encode()
        return b"\x00\xff" + good.encode()[3:] + self.junk(1, 20)

    def svp_item(self):
        kind = self.rng.randrange(3)
        if kind == 0:
            return self.junk()
        if kind == 1:
            return b"depth_m,speed_m_s\n0,abc\n-5,99999\n"
        return b""

    def kctrl_item(self):
        # Never a well-formed command: 457 (stop pinging) or a good profile would change the run.
        kind = self.rng.randrange(5)
        if kind == 0:
            return self.junk()
        if kind == 1:  # an unknown code
            return b"$KSSIS,%d,EM2040_1\r\n" % self.rng.randint(1000, 99999)
        if kind == 2:  # a code without its sounder
            return b"$KSSIS,458"
        if kind == 3:  # an S01 profile with a wrong checksum
            return (b"$MVS01,00000,0002,120000,17,12,2026,\r\n0.00,1500.0,10.00,35.00,\r\n"
                    b"50.00,1490.0,8.00,35.00,\r\n6518.50,N,16824.47,W,0.0,,soak,*00\\\r\n")
        return b"$KSSIS," + b"9" * 3000

    def s7k_item(self):
        kind = self.rng.randrange(4)
        req = bytearray(self.s7k_request or self.junk(100, 200))
        if kind == 0:
            return self.junk(1, 2000)
        if kind == 1:  # a few bits flipped
            for _ in range(self.rng.randint(1, 8)):
                i = self.rng.randrange(len(req))
                req[i] ^= 1 << self.rng.randrange(8)
            return bytes(req)
        if kind == 2:  # cut short
            return bytes(req[: self.rng.randint(1, len(req) - 1)])
        return bytes(req) + self.junk(1, 64)  # trailing garbage after a good request

    def modbus_item(self, tid):
        items = [
            mbap(tid, struct.pack(">BHH", 3, 0, 126)),              # 126 registers: > 125
            mbap(tid, struct.pack(">BHH", 4, 0, 126)),
            mbap(tid, struct.pack(">BHH", 1, 0, 2001)),             # 2001 coils
            mbap(tid, b"\x03"),                                     # a function code alone
            mbap(tid, b"\x04"),
            mbap(tid, b"\x2b\x0e\x01\x00"),                         # unknown function
            mbap(tid, b"\x07"),                                     # read exception status
            # FC 23: read 126 (illegal), write holding 0 = 1 (0.01 Hz): must not be applied
            mbap(tid, struct.pack(">BHHHHBH", 0x17, 0, 126, 0, 1, 2, 1)),
            mbap(tid, struct.pack(">BHH", 6, 7, 5000)),             # datagram loss 500 %
            mbap(tid, struct.pack(">BHH", 3, 0, 8), protocol=7),    # not Modbus: closes
            mbap(tid, struct.pack(">BHH", 3, 0, 8))[:9],            # half a frame
            self.junk(1, 40),
        ]
        return self.rng.choice(items)

    def tcp_send(self, port, data, expect_reply):
        try:
            with socket.create_connection((LOCAL, port), timeout=1.0) as s:
                s.settimeout(1.0)
                s.sendall(data)
                if expect_reply:
                    try:
                        if s.recv(512):
                            self.modbus_answered += 1
                        else:
                            self.modbus_closed += 1
                    except socket.timeout:
                        pass
        except OSError:
            pass

    def run(self):
        a = self.args
        period = 1.0 / a.hostile_hz
        k = 0
        nxt = time.monotonic()
        while time.monotonic() < self.deadline:
            nxt += period
            target = ("nav", "svp", "s7k", "modbus", "kctrl")[k % 5]
            k += 1
            try:
                if target == "nav":
                    self.udp.sendto(self.nav_item(), (LOCAL, a.nav_port))
                elif target == "svp":
                    self.udp.sendto(self.svp_item(), (LOCAL, a.svp_port))
                elif target == "kctrl":
                    self.udp.sendto(self.kctrl_item(), (LOCAL, a.kctrl_port))
                elif target == "s7k":
                    self.tcp_send(a.s7k_port, self.s7k_item(), False)
                else:
                    self.tcp_send(a.modbus_port, self.modbus_item(k & 0xFFFF), True)
                self.sent[target] += 1
            except OSError:
                pass
            time.sleep(max(0.0, nxt - time.monotonic()))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for name in ("nav-port", "svp-port", "s7k-port", "modbus-port", "kmall-port", "all-port",
                 "kctrl-port"):
        p.add_argument("--" + name, type=int, required=True)
    p.add_argument("--duration-s", type=float, required=True)
    p.add_argument("--hostile-hz", type=float, default=8.0)
    p.add_argument("--poll-s", type=float, default=5.0)
    p.add_argument("--s7k-request", default="")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--csv-out", required=True)
    p.add_argument("--summary-out", required=True)
    a = p.parse_args()
    deadline = time.monotonic() + a.duration_s
    sinks = {"kmall_udp": Sink(a.kmall_port, deadline), "all_udp": Sink(a.all_port, deadline)}
    poller = ModbusPoller(a.modbus_port, a.poll_s, deadline, a.csv_out)
    hostile = Hostile(a, deadline)
    threads = list(sinks.values()) + [poller, hostile]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=a.duration_s + 10.0)
    summary = {
        "udp_sinks": {n: {"datagrams": s.datagrams, "bytes": s.bytes} for n, s in sinks.items()},
        "modbus_polls_ok": poller.ok, "modbus_polls_failed": poller.failed,
        "modbus_max_latency_s": round(poller.max_latency_s, 4), "last_registers": poller.last,
        "hostile_sent": hostile.sent, "hostile_modbus_answered": hostile.modbus_answered,
        "hostile_modbus_closed": hostile.modbus_closed,
    }
    with open(a.summary_out, "w") as f:
        json.dump(summary, f, indent=1)


if __name__ == "__main__":
    main()
