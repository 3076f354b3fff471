"""A controller for `pardyn plant` (or a robot that speaks the same protocol), written from
docs/protocol.md alone with Python's standard library: no pardyn, no numpy.

    python3 python/examples/protocol_client.py [--plant 127.0.0.1:47001] [--listen 127.0.0.1:47000]
        [--move 0.005] [--seconds 2] [--mode position|zero] [--key FILE] [--log states.csv]

It waits for the first robot state, then commands every actuator to its first position plus
`--move` (m or rad) in position mode, one command per robot state received, and writes every robot
state it receives to `--log` (t_ns, sequence, q1..q6, dq1..dq6, tau1..tau6). With `--mode zero` it
commands zero force instead (the platform falls). It exits 1 when a datagram fails the checks.
"""

import argparse
import hmac
import hashlib
import socket
import struct
import sys
import time
import zlib

MAGIC = b"PDYN"
VERSION = 1
ROBOT_STATE, COMMAND, SETPOINT, STATUS = 1, 2, 3, 4
PAYLOAD = {ROBOT_STATE: 144, COMMAND: 152, SETPOINT: 144, STATUS: 96}
FLAG_MAC = 1 << 15
MODES = {"force": 0, "position": 1, "safe-hold": 2, "zero": 3}
HEADER = struct.Struct("<4sBBHIQHH")  # magic, version, type, flags, sequence, timestamp, length, reserved


def encode(kind, flags, sequence, timestamp_ns, payload, key=None):
    if key is not None:
        flags |= FLAG_MAC
    body = HEADER.pack(MAGIC, VERSION, kind, flags, sequence, timestamp_ns, len(payload), 0) + payload
    if key is not None:
        body += hmac.new(key, body, hashlib.sha256).digest()[:16]
    return body + struct.pack("<I", zlib.crc32(body))


def decode(datagram, key=None):
    """(type, flags, sequence, timestamp_ns, payload), or raises ValueError naming the check."""
    if len(datagram) < 28:
        raise ValueError("length")
    magic, version, kind, flags, sequence, timestamp, length, _ = HEADER.unpack_from(datagram)
    if magic != MAGIC:
        raise ValueError("magic")
    if version != VERSION or kind not in PAYLOAD:
        raise ValueError("version")
    mac = 16 if flags & FLAG_MAC else 0
    if length != PAYLOAD[kind] or len(datagram) != 24 + length + mac + 4:
        raise ValueError("length")
    (crc,) = struct.unpack_from("<I", datagram, len(datagram) - 4)
    if zlib.crc32(datagram[:-4]) != crc:
        raise ValueError("checksum")
    if key is not None:
        if not mac:
            raise ValueError("missing MAC")
        signed = datagram[: 24 + length]
        if not hmac.compare_digest(hmac.new(key, signed, hashlib.sha256).digest()[:16], datagram[24 + length : -4]):
            raise ValueError("MAC")
    return kind, flags & ~FLAG_MAC, sequence, timestamp, datagram[24 : 24 + length]


def robot_state(payload):
    v = struct.unpack("<18d", payload)
    return v[0:6], v[6:12], v[12:18]


FLAG_STATE_SEQUENCE = 1  # a command's flag bit 0: it names the robot state it answers


def command(mode, tau, q, q_dot, state_sequence=0):
    return struct.pack("<B3xI18d", MODES[mode], state_sequence, *tau, *q, *q_dot)


def address(text):
    host, port = text.rsplit(":", 1)
    return host, int(port)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--plant", default="127.0.0.1:47001")
    p.add_argument("--listen", default="127.0.0.1:47000")
    p.add_argument("--move", type=float, default=0.005)
    p.add_argument("--seconds", type=float, default=2.0)
    p.add_argument("--mode", choices=["position", "zero"], default="position")
    p.add_argument("--key")
    p.add_argument("--log")
    a = p.parse_args()
    key = open(a.key, "rb").read() if a.key else None
    plant = address(a.plant)
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(address(a.listen))
    s.settimeout(5.0)
    log = open(a.log, "w") if a.log else None
    if log:
        names = [f"{c}{i}" for c in ("q", "dq", "tau") for i in range(1, 7)]
        log.write(",".join(["t_ns", "sequence"] + names) + "\n")
    sequence, target, last, received = 0, None, None, 0
    end = time.monotonic() + a.seconds
    while time.monotonic() < end:
        datagram, sender = s.recvfrom(2048)
        if sender != plant:
            continue
        try:
            kind, _, seq, t_ns, payload = decode(datagram, key)
        except ValueError as e:
            sys.exit(f"a datagram from the plant failed the {e} check")
        if kind != ROBOT_STATE:
            sys.exit(f"the plant sent a message of type {kind}")
        if last is not None and not 0 < (seq - last) % 2**32 < 2**31:
            sys.exit(f"sequence {seq} after {last}: not newer")
        last = seq
        received += 1
        q, q_dot, tau = robot_state(payload)
        if log:
            log.write(",".join(map(repr, [t_ns, seq, *q, *q_dot, *tau])) + "\n")
        if target is None:
            target = [v + a.move for v in q]
        body = command(a.mode, [0.0] * 6, target, [0.0] * 6, seq)
        s.sendto(encode(COMMAND, FLAG_STATE_SEQUENCE, sequence, time.monotonic_ns(), body, key), plant)
        sequence = (sequence + 1) % 2**32
    print(f"{received} robot states received; last q = [{', '.join(f'{v:.6f}' for v in q)}]")


if __name__ == "__main__":
    main()
