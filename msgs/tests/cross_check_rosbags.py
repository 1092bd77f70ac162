#!/usr/bin/env python3
"""Cross-check pumpsph-msgs' CDR codec and schema texts against rosbags.

Usage (from the workspace root, in a venv with `pip install rosbags`):

    python msgs/tests/cross_check_rosbags.py

Steps:
1. `cargo test -p pumpsph-msgs --test cross_check_samples` writes our encodings and schema
   texts of the samples (tests/common/mod.rs) to a temporary directory;
2. rosbags decodes our bytes; the values are compared with the same samples built here;
3. rosbags encodes the samples (little and big endian) and the Rust test decodes them;
4. rosbags parses our MCAP schema text of every type (PumpState included) and the parsed
   fields are compared with the types registered from the .msg files.
Padding bytes are not compared (Fast CDR leaves garbage there); decoded values are.
Exit status 0 when everything agrees.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from rosbags.typesys import Stores, get_typestore, get_types_from_msg

MSGS = Path(__file__).resolve().parent.parent
WORKSPACE = MSGS.parent
OWN = {
    'pumpsph_msgs/msg/FlowRate': MSGS / 'ros/pumpsph_msgs/msg/FlowRate.msg',
    'pumpsph_msgs/msg/PumpState': MSGS / 'ros/pumpsph_msgs/msg/PumpState.msg',
    'pumpsph_msgs/msg/PeriodStatistics': MSGS / 'ros/pumpsph_msgs/msg/PeriodStatistics.msg',
    'pumpsph_msgs/msg/PumpStateStats': MSGS / 'ros/pumpsph_msgs/msg/PumpStateStats.msg',
}


def make_store():
    store_id = getattr(Stores, 'ROS2_KILTED', None) or Stores.LATEST
    store = get_typestore(store_id)
    types = {}
    for name, path in OWN.items():
        types.update(get_types_from_msg(path.read_text(), name))
    store.register(types)
    return store, store_id


def samples(store):
    """The values of tests/common/mod.rs, as rosbags objects."""
    t = store.types
    Time = t['builtin_interfaces/msg/Time']
    Header = t['std_msgs/msg/Header']
    Vector3 = t['geometry_msgs/msg/Vector3']
    Wrench = t['geometry_msgs/msg/Wrench']
    KeyValue = t['diagnostic_msgs/msg/KeyValue']
    Status = t['diagnostic_msgs/msg/DiagnosticStatus']
    Stats = t['pumpsph_msgs/msg/PeriodStatistics']

    def stats(mean, stddev, lo, hi):
        return Stats(mean=mean, stddev=stddev, min=lo, max=hi)

    time = Time(sec=12, nanosec=345_000_000)
    header = Header(stamp=time, frame_id='discharge_flange')
    vector3 = Vector3(x=1.5, y=-2.25, z=3.125)
    wrench = Wrench(force=vector3, torque=Vector3(x=0.0, y=0.0, z=-12.75))
    key_value = KeyValue(key='particles_lost', value='7')
    status = Status(
        level=1, name='pumpsph/solver', message='particles lost', hardware_id='',
        values=[key_value, KeyValue(key='dt', value='1e-5')],
    )
    return {
        'Time': ('builtin_interfaces/msg/Time', time),
        'Header': ('std_msgs/msg/Header', header),
        'Float64': ('std_msgs/msg/Float64', t['std_msgs/msg/Float64'](data=1450.5)),
        'FluidPressure': ('sensor_msgs/msg/FluidPressure', t['sensor_msgs/msg/FluidPressure'](
            header=header, fluid_pressure=101_325.25, variance=0.0)),
        'Vector3': ('geometry_msgs/msg/Vector3', vector3),
        'Wrench': ('geometry_msgs/msg/Wrench', wrench),
        'WrenchStamped': ('geometry_msgs/msg/WrenchStamped', t['geometry_msgs/msg/WrenchStamped'](
            header=Header(stamp=time, frame_id='shaft'), wrench=wrench)),
        'Clock': ('rosgraph_msgs/msg/Clock', t['rosgraph_msgs/msg/Clock'](
            clock=Time(sec=-3, nanosec=999_999_999))),
        'KeyValue': ('diagnostic_msgs/msg/KeyValue', key_value),
        'DiagnosticStatus': ('diagnostic_msgs/msg/DiagnosticStatus', status),
        'DiagnosticArray': ('diagnostic_msgs/msg/DiagnosticArray', t['diagnostic_msgs/msg/DiagnosticArray'](
            header=header,
            status=[status, Status(level=0, name='ok', message='', hardware_id='', values=[])])),
        'FlowRate': ('pumpsph_msgs/msg/FlowRate', t['pumpsph_msgs/msg/FlowRate'](
            header=header, flow_rate=0.0125)),
        'PumpState': ('pumpsph_msgs/msg/PumpState', t['pumpsph_msgs/msg/PumpState'](
            header=Header(stamp=time, frame_id='shaft'),
            suction_pressure=-1500.5, discharge_pressure=95_000.25, flow_rate=0.0125,
            shaft_torque=-12.75, shaft_speed_rpm=1449.0, commanded_speed_rpm=1450.0,
            head=9.84, hydraulic_power=1206.26, shaft_power=1934.6, efficiency=0.6235,
            euler_shaft_power=1900.0, step=123_456_789_012, dt=1.0e-5,
            particle_count=250_000, particles_lost=7, health=1,
            health_message='7 particles lost — ünïcode ok')),
        'String': ('std_msgs/msg/String', t['std_msgs/msg/String'](
            data='{"scene": "pump_2d", "dp_m": 0.007, "note": "ünïcode"}')),
        'PeriodStatistics': ('pumpsph_msgs/msg/PeriodStatistics', stats(-118.5, 12.25, -140.0, -97.75)),
        'PumpStateStats': ('pumpsph_msgs/msg/PumpStateStats', t['pumpsph_msgs/msg/PumpStateStats'](
            header=Header(stamp=time, frame_id='shaft'), period=0.01, steps=1830,
            suction_pressure=stats(95_000.25, 2500.5, 90_000.0, 99_000.0),
            discharge_pressure=stats(-118.5, 12.25, -140.0, -97.75),
            flow_rate=stats(0.0125, 0.0005, 0.0115, 0.013),
            shaft_torque=stats(-118.5, 12.25, -140.0, -97.75),
            head=stats(33.5, 1.25, 31.0, 36.0),
            shaft_power=stats(-118.5, 12.25, -140.0, -97.75),
            wall_time=4.75, real_time_factor=0.002_105)),
    }


def differences(a, b, path=''):
    """Field-by-field differences between two rosbags values (floats compared exactly)."""
    if hasattr(a, '__dataclass_fields__'):
        out = []
        for name in a.__dataclass_fields__:
            if name == '__msgtype__':
                continue
            out += differences(getattr(a, name), getattr(b, name, None), f'{path}.{name}')
        return out
    if isinstance(a, (list, tuple)) or hasattr(a, 'tolist'):
        a, b = list(a), list(b) if b is not None else None
        if b is None or len(a) != len(b):
            return [f'{path}: length {len(a)} != {None if b is None else len(b)}']
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in differences(x, y, f'{path}[{i}]')]
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return []
    return [] if a == b else [f'{path}: {a!r} != {b!r}']


def fields_of(typesdict, name):
    """Field names and type descriptions of `name` in a rosbags typesdict (comparable form)."""
    consts, fields = typesdict[name]
    return sorted(consts), [(f[0], repr(f[1])) for f in fields]


def main() -> int:
    store, store_id = make_store()
    print(f'rosbags typestore: {store_id.value}')
    values = samples(store)
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        ours, peer = Path(tmp, 'ours'), Path(tmp, 'peer')
        peer.mkdir()
        cargo = ['cargo', 'test', '-q', '-p', 'pumpsph-msgs', '--test', 'cross_check_samples']
        subprocess.run(cargo, cwd=WORKSPACE, check=True,
                       env={**os.environ, 'PUMPSPH_MSGS_SAMPLE_DIR': str(ours)})

        for name, (typename, expected) in values.items():
            # 2. rosbags decodes our bytes.
            raw = Path(ours, f'{name}.cdr').read_bytes()
            if Path(ours, f'{name}.type.txt').read_text() != typename:
                failures.append(f'{name}: Rust TYPE_NAME differs from {typename}')
            try:
                got = store.deserialize_cdr(raw, typename)
                diff = differences(expected, got)
            except Exception as exc:  # noqa: BLE001 - report any rosbags failure
                diff = [f'rosbags could not decode: {exc!r}']
            mine = bytes(store.serialize_cdr(expected, typename, little_endian=True))
            same_bytes = mine == raw
            print(f'{name:17} rust->rosbags {"ok" if not diff else "FAIL"}'
                  f'  ({len(raw)} bytes, byte-identical to rosbags: {same_bytes})')
            failures += [f'{name}{d}' for d in diff]

            # 3. rosbags encodes for the Rust decoder.
            Path(peer, f'{name}.le.cdr').write_bytes(mine)
            Path(peer, f'{name}.be.cdr').write_bytes(
                bytes(store.serialize_cdr(expected, typename, little_endian=False)))

            # 4. rosbags parses our schema text; parsed fields match the registered types.
            schema = Path(ours, f'{name}.schema.txt').read_text()
            try:
                parsed = get_types_from_msg(schema, typename)
                reference = {}
                for dep in parsed:
                    reference[dep] = (store.fielddefs[dep][0], store.fielddefs[dep][1])
                bad = [dep for dep in parsed if fields_of(parsed, dep) != fields_of(reference, dep)]
                missing = {typename} - set(parsed)
                if bad or missing:
                    failures.append(f'{name}: schema parsed differently for {bad or missing}')
                elif name == 'PumpState':
                    print(f'PumpState schema parsed by rosbags: {sorted(parsed)}')
            except Exception as exc:  # noqa: BLE001
                failures.append(f'{name}: rosbags rejects our schema text: {exc!r}')

        proc = subprocess.run([*cargo, '--', '--nocapture'], cwd=WORKSPACE,
                              env={**os.environ, 'PUMPSPH_MSGS_PEER_DIR': str(peer)},
                              capture_output=True, text=True)
        if proc.returncode != 0:
            failures.append('Rust could not decode rosbags payloads:\n' + proc.stdout + proc.stderr)
        else:
            print('rosbags->rust ok (' + ' '.join(
                line for line in proc.stdout.splitlines() if 'decoded' in line) + ')')

    try:
        print('PumpState RIHS01:', store.hash_rihs01('pumpsph_msgs/msg/PumpState'))
    except Exception as exc:  # noqa: BLE001 - informative only
        print('RIHS01 hash not available:', exc)

    for f in failures:
        print('FAIL', f)
    print(f'{len(values) * 4 - len(failures)} passed, {len(failures)} failed')
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main())
