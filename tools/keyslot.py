#!/usr/bin/env python3
"""The ECU's key slot (firmware/secoc/key_slot.hpp): write one, read and check one in an image.

    tools/keyslot.py make --key HEX32 [--epoch N] --out slot.bin
        a 32-byte slot: magic "HDLK", version 1, epoch, the 128-bit key, 0xFFFFFFFF, CRC-32
    tools/keyslot.py provision --elf IN.elf --slot slot.bin --out OUT.elf
        a copy of the image with its .hlad_key_slot section replaced (arm-none-eabi-objcopy)
    tools/keyslot.py check --blank build/arm/hlad-ecu.elf --test build/arm/hlad-ecu-qemu.elf
        make image's check: the production image's slot is erased flash and the test key is
        nowhere in it; the QEMU image's slot is the test slot, byte for byte as this script
        writes it (an implementation of the format apart from the C++ one)

The key is never printed. The test key ("hlad TEST KEY 00", firmware/secoc/test_key.hpp) is
public: never provision it in a vehicle. Python 3 standard library and binutils.
"""
import argparse
import os
import struct
import subprocess
import sys
import tempfile
import zlib

MAGIC = 0x4B4C4448  # "HDLK" in flash
VERSION = 1
TEST_KEY = b"hlad TEST KEY 00"


def make_slot(key, epoch):
    if len(key) != 16:
        raise ValueError("the key must be 16 bytes (32 hex digits)")
    if not 0 <= epoch <= 0xFFFF:
        raise ValueError("the epoch must be in 0..65535")
    body = struct.pack("<IHH16sI", MAGIC, VERSION, epoch, key, 0xFFFFFFFF)
    return body + struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF)  # CRC-32 IEEE 802.3


def read_section(objcopy, elf):
    fd, path = tempfile.mkstemp(suffix=".bin")
    os.close(fd)
    try:
        subprocess.run([objcopy, "-O", "binary", "--only-section=.hlad_key_slot", elf, path], check=True)
        with open(path, "rb") as f:
            return f.read()
    finally:
        os.unlink(path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--objcopy", default="arm-none-eabi-objcopy")
    sub = ap.add_subparsers(dest="cmd", required=True)
    m = sub.add_parser("make")
    m.add_argument("--key", required=True)
    m.add_argument("--epoch", type=int, default=0)
    m.add_argument("--out", required=True)
    p = sub.add_parser("provision")
    p.add_argument("--elf", required=True)
    p.add_argument("--slot", required=True)
    p.add_argument("--out", required=True)
    c = sub.add_parser("check")
    c.add_argument("--blank", required=True)
    c.add_argument("--test", required=True)
    args = ap.parse_args()
    if args.cmd == "make":
        try:
            slot = make_slot(bytes.fromhex(args.key), args.epoch)
        except ValueError as e:
            print(f"keyslot: {e}", file=sys.stderr)
            return 2
        with open(args.out, "wb") as f:
            f.write(slot)
        print(f"keyslot: {args.out}: 32-byte slot, epoch {args.epoch} (the key is not printed)")
        return 0
    if args.cmd == "provision":
        with open(args.slot, "rb") as f:
            if len(f.read()) != 32:
                print("keyslot: the slot file must be 32 bytes", file=sys.stderr)
                return 2
        subprocess.run([args.objcopy, f"--update-section=.hlad_key_slot={args.slot}", args.elf, args.out],
                       check=True)
        print(f"keyslot: {args.out}: {args.elf} with the slot of {args.slot}")
        return 0
    ok = True
    blank = read_section(args.objcopy, args.blank)
    with open(args.blank, "rb") as f:
        leaked = TEST_KEY in f.read()
    erased = blank == b"\xff" * 32
    if not erased or leaked:
        print(f"keyslot: FAIL {args.blank}: slot {'blank' if erased else 'NOT blank'}, "
              f"test key {'PRESENT' if leaked else 'absent'}")
        ok = False
    else:
        print(f"keyslot: ok {os.path.basename(args.blank)}: the slot is erased flash (0xFF x 32), "
              "the test key is not in the image")
    test = read_section(args.objcopy, args.test)
    if test != make_slot(TEST_KEY, 0):
        print(f"keyslot: FAIL {args.test}: the slot is not the test slot")
        ok = False
    else:
        print(f"keyslot: ok {os.path.basename(args.test)}: the slot is the test slot (CRC-32 as written here)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
