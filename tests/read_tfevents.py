#!/usr/bin/python3
"""Reads a TensorBoard event file independently of meshlm's writer: checks
both masked CRC32C of every record (its own table-free CRC), decodes each
payload with its own protobuf wire-format reader (after `protoc --decode_raw`
has accepted it: protoc's text cannot be read back, since it shows a string
that happens to parse as a message, such as "eval/cd", as that message),
and prints one JSON object per event:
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


def varint(buf, pos):
    value, shift = 0, 0
    while True:
        byte = buf[pos]
        pos += 1
        value |= (byte & 0x7F) << shift
        shift += 7
        if not byte & 0x80:
            return value, pos


def wire_fields(buf):
    """Protobuf wire format -> list of (field, value): an int for varints,
    bytes for length-delimited, fixed32 and fixed64 fields."""
    out, pos = [], 0
    while pos < len(buf):
        key, pos = varint(buf, pos)
        field, wire = key >> 3, key & 7
        if wire == 0:
            value, pos = varint(buf, pos)
        elif wire == 1:
            value, pos = buf[pos:pos + 8], pos + 8
        elif wire == 2:
            length, pos = varint(buf, pos)
            value, pos = buf[pos:pos + length], pos + length
        elif wire == 5:
            value, pos = buf[pos:pos + 4], pos + 4
        else:
            raise ValueError(f"wire type {wire} at byte {pos}")
        out.append((field, value))
    return out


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
        subprocess.run(["protoc", "--decode_raw"], input=payload, capture_output=True, check=True)
        event = {"step": 0, "values": {}}
        for field, value in wire_fields(payload):
            if field == 1:
                event["wall_time"] = struct.unpack("<d", value)[0]
            elif field == 2:
                event["step"] = value
            elif field == 3:
                event["file_version"] = value.decode()
            elif field == 5:
                for entry_field, entry in wire_fields(value):  # Summary.value, repeated
                    if entry_field != 1:
                        continue
                    parts = dict(wire_fields(entry))
                    event["values"][parts[1].decode()] = struct.unpack("<f", parts[2])[0]
        print(json.dumps(event))
        pos += 16 + length
        index += 1


if __name__ == "__main__":
    main(sys.argv[1])
