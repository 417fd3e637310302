#!/usr/bin/python3
"""Counts the multicast frames crossing the bridge of a multi-host test (run inside the bridge's
network namespace, as root): every frame whose destination MAC has the group bit set, except
broadcast (ARP), received on any port of the bridge. The kernel filters (classic BPF on the
packet socket), so unicast DDS traffic costs nothing here. On SIGTERM writes one JSON line to
OUT: {"multicast_frames": N, "examples": [...]} (up to 5 frames: source, destination MAC, IPv4
destination and UDP port when present) and exits 0.

Usage: multihost_sniff.py OUT READY   (READY: a file made once the socket listens)
"""
import ctypes
import json
import signal
import socket
import struct
import sys

ETH_P_ALL = 0x0003
SO_ATTACH_FILTER = 26
PACKET_OUTGOING = 4

# ldb [0]; jset #1 -> accept, else drop: the group bit of the destination MAC.
BPF = [
    (0x30, 0, 0, 0x00000000),
    (0x45, 0, 1, 0x00000001),
    (0x06, 0, 0, 0x00040000),
    (0x06, 0, 0, 0x00000000),
]


def main():
    out, ready = sys.argv[1], sys.argv[2]
    s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
    prog = b"".join(struct.pack("HBBI", *ins) for ins in BPF)
    # struct sock_fprog {unsigned short len; struct sock_filter *filter;}: the kernel copies it.
    cbuf = ctypes.create_string_buffer(prog, len(prog))
    buf = struct.pack("HL", len(BPF), ctypes.addressof(cbuf))
    s.setsockopt(socket.SOL_SOCKET, SO_ATTACH_FILTER, buf)
    count = 0
    examples = []

    def finish(*_):
        with open(out, "w") as f:
            f.write(json.dumps({"multicast_frames": count, "examples": examples}) + "\n")
        sys.exit(0)

    signal.signal(signal.SIGTERM, finish)
    open(ready, "w").close()
    while True:
        frame, addr = s.recvfrom(65535)
        ifname, pkttype = addr[0], addr[2]
        # Each frame once: where it enters the bridge (a port's ingress), not its copies out.
        if pkttype == PACKET_OUTGOING or not ifname.startswith("v-"):
            continue
        dst = frame[0:6]
        if dst == b"\xff" * 6:
            continue
        count += 1
        if len(examples) < 5:
            ex = {"port": ifname, "dst_mac": dst.hex(":"), "src_mac": frame[6:12].hex(":")}
            if frame[12:14] == b"\x08\x00" and len(frame) >= 34:
                ex["ipv4_dst"] = socket.inet_ntoa(frame[30:34])
                ihl = (frame[14] & 0x0F) * 4
                if frame[23] == 17 and len(frame) >= 14 + ihl + 4:
                    ex["udp_dst_port"] = struct.unpack("!H", frame[14 + ihl + 2:14 + ihl + 4])[0]
            examples.append(ex)


if __name__ == "__main__":
    main()
