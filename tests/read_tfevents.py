#!/usr/bin/python3
"""Reads a TensorBoard event file independently of meshlm's writer: checks
both masked CRC32C of every record (its own table-free CRC), decodes each
payload with `protoc --decode_raw`, and prints one JSON object per event:
{"step": N, "wall_time": T, "file_version": "...", "values": {tag: value}}.
Exits 1 naming the record on a bad CRC or a truncated file."""
import json
import struct
import subprocess
import sys


def crc32c(data):
    crc = 0xFFFFFFFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = (crc >> 1) ^ (0x82F63B78 if crc & 1 else 0)
    return crc ^ 0xFFFFFFFF


def masked(data):
    c = crc32c(data)
    return (((c >> 15) | (c << 17)) + 0xA282EAD8) & 0xFFFFFFFF


def parse_raw(lines):
    """protoc --decode_raw text -> list of (field, value or nested list)."""
    out = []
    while lines:
        line = lines.pop(0).strip()
        if line == "}":
            return out
        if line.endswith("{"):
            out.append((int(line[:-1].strip()), parse_raw(lines)))
        else:
            field, value = line.split(":", 1)
            out.append((int(field), value.strip()))
    return out


def fixed(text, fmt, size):
    return struct.unpack(fmt, int(text, 16).to_bytes(size, "little"))[0]


def main(path):
    data = open(path, "rb").read()
    pos, index = 0, 0
    while pos < len(data):
        if pos + 12 > len(data):
            sys.exit(f"{path}: record {index}: truncated header")
        header = data[pos:pos + 8]
        (length,) = struct.unpack("<Q", header)
        (length_crc,) = struct.unpack("<I", data[pos + 8:pos + 12])
        if masked(header) != length_crc:
            sys.exit(f"{path}: record {index}: bad length CRC")
        payload = data[pos + 12:pos + 12 + length]
        (data_crc,) = struct.unpack("<I", data[pos + 12 + length:pos + 16 + length])
        if len(payload) != length or masked(payload) != data_crc:
            sys.exit(f"{path}: record {index}: bad data CRC or truncated")
        text = subprocess.run(["protoc", "--decode_raw"], input=payload, capture_output=True, check=True).stdout.decode()
        event = {"step": 0, "values": {}}
        for field, value in parse_raw(text.splitlines()):
            if field == 1:
                event["wall_time"] = fixed(value, "<d", 8)
            elif field == 2:
                event["step"] = int(value)
            elif field == 3:
                event["file_version"] = json.loads(value)
            elif field == 5:
                for _, entry in value:  # Summary.value, repeated
                    fields = dict(entry)
                    event["values"][json.loads(fields[1])] = fixed(fields[2], "<f", 4)
        print(json.dumps(event))
        pos += 16 + length
        index += 1


if __name__ == "__main__":
    main(sys.argv[1])
