#!/usr/bin/env python3
"""hlad.dbc in a standard tool: canmatrix (Debian's python3-canmatrix) loads it, sees every message
hlad-dbcgen --report lists, the secured messages' FRESHNESS and MAC where firmware/secoc writes
them, their HladSecOcDataId, and packs FRESHNESS, MAC and COUNTER into the bytes derived by hand
(the same case as test_secoc's layout test).

    dbc_in_canmatrix.py HLAD_DBCGEN can_dbc/hlad.dbc
"""
import logging
import re
import subprocess
import sys

import canmatrix.formats

SECURED = {"ECU_SteeringCmd": 256, "ECU_AccelCmd": 257, "VEH_SteerStatus": 304, "VEH_PowertrainStatus": 305}


def main():
    dbcgen, path = sys.argv[1], sys.argv[2]
    logging.disable(logging.WARNING)  # canmatrix warns about attributes it does not know
    db = list(canmatrix.formats.loadp(path).values())[0]
    report = subprocess.run([dbcgen, path, "--report"], check=True, capture_output=True, text=True).stdout
    ours = {m.group(1): int(m.group(2), 16) for m in re.finditer(r"^(\w+)\s+0x([0-9a-fA-F]+)\s", report, re.M)}
    theirs = {f.name: f.arbitration_id.id for f in db.frames}
    failures = []
    if ours != theirs:
        failures.append(f"messages differ: hlad-dbcgen {sorted(ours.items())}, canmatrix {sorted(theirs.items())}")
    for name, data_id in SECURED.items():
        f = db.frame_by_name(name)
        sig = {s.name: (s.start_bit, s.size, s.is_little_endian, s.is_signed) for s in f.signals}
        if sig.get("FRESHNESS") != (20, 8, True, False) or sig.get("MAC") != (28, 24, True, False):
            failures.append(f"{name}: FRESHNESS {sig.get('FRESHNESS')}, MAC {sig.get('MAC')}")
        if int(f.attributes.get("HladSecOcDataId", 0)) != data_id or f.size != 8:
            failures.append(f"{name}: data id {f.attributes.get('HladSecOcDataId')}, {f.size} bytes")
    f = db.frame_by_name("ECU_SteeringCmd")
    data = bytes(f.encode({"STEER_ANGLE_REQ": 0, "STEER_REQ_ACTIVE": 0, "FRESHNESS": 0xA7, "MAC": 0xC3B2A1,
                           "COUNTER": 5, "CHECKSUM": 0}))
    if data[2:7] != bytes([0x70, 0x1A, 0x2A, 0x3B, 0x5C]):
        failures.append(f"FRESHNESS 0xA7, MAC 0xC3B2A1, COUNTER 5 packed as {data.hex()}")
    for line in failures:
        print(f"dbc_in_canmatrix: FAIL {line}")
    if not failures:
        print(f"dbc_in_canmatrix: canmatrix loads {path}: {len(theirs)} messages as hlad-dbcgen sees them, "
              f"{len(SECURED)} secured with FRESHNESS at 20..27 and MAC at 28..51, packed as derived by hand")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
