#!/usr/bin/env python3
"""Writes the seed corpus for frame_decoder_fuzz (fuzz/corpus/). Layouts follow
docs/wire-format.md: Ethernet [802.1Q] IPv4 UDP coordinate_metadata [telemetry]."""
import os
import struct

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")


def coordinate_metadata(sid, cells=15):
    fixed = struct.pack(">HHhhhhhhhHH", sid, 1, 1234, -567, 89, 0, 0, 0, 10000, 1, 0)
    return fixed + b"".join(struct.pack(">H", 600 if i in (9, 13) else 3) for i in range(cells))


def telemetry(ingress, egress, flags, in_port=0, out_port=1):
    return struct.pack(">QQHHHH", ingress, egress, 94, in_port, out_port, flags)


def frame(payload, port=18007, vlan=None):
    udp = struct.pack(">HHHH", 18005, port, 8 + len(payload), 0) + payload
    ip = struct.pack(">BBHHHBBH4s4s", 0x45, 0, 20 + len(udp), 0, 0x4000, 64, 17, 0,
                     bytes([10, 0, 0, 1]), bytes([10, 0, 0, 2]))
    eth = bytes([2, 0, 0, 0, 0, 2, 2, 0, 0, 0, 0, 1])
    if vlan is not None:
        eth += struct.pack(">HH", 0x8100, vlan)
    return eth + struct.pack(">H", 0x0800) + ip + udp


seeds = {
    "command-no-telemetry": frame(coordinate_metadata(1)),
    "command-tremor-telemetry-vlan": frame(coordinate_metadata(2) + telemetry(1000, 1120, 0x1020), vlan=0xC064),
    "clone-pose-correction": frame(coordinate_metadata(3) + telemetry(5 << 32 | 999999900, 6 << 32 | 240, 0x1011, 1, 1)),
    "no-fsr-cells": frame(coordinate_metadata(4, cells=0), port=18008),
    "wrong-port": frame(coordinate_metadata(5), port=5353),
    "short-payload": frame(coordinate_metadata(6)[:40]),
    "runt": bytes(10),
}
os.makedirs(HERE, exist_ok=True)
for name, data in seeds.items():
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(data)
