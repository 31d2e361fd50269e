#!/usr/bin/env python3
"""Captures every packet on the loopback interface for a while (a raw AF_PACKET socket:
root, or root in a user namespace of the test's own) and counts the packets that hold
each given byte string in clear.

usage: capture_loopback.py SECONDS NEEDLE... ; prints "packets N" then "NEEDLE count"
"""
import socket
import sys
import time

seconds = float(sys.argv[1])
needles = [n.encode() for n in sys.argv[2:]]
capture = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(0x0003))  # ETH_P_ALL
capture.bind(("lo", 0))
capture.settimeout(0.2)
counts = {n: 0 for n in needles}
packets = 0
end = time.monotonic() + seconds
while time.monotonic() < end:
    try:
        frame = capture.recv(70000)
    except socket.timeout:
        continue
    packets += 1
    for n in needles:
        if n in frame:
            counts[n] += 1
print(f"packets {packets}")
for n in needles:
    print(f"{n.decode()} {counts[n]}")
