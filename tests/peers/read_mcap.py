#!/usr/bin/env python3
"""Read pumpsph recordings with the Python `mcap` + `mcap-ros2-support` reader and with
`rosbags` (AnyReader), decoding every message. Arguments: .mcap files or rosbag2 directories;
`--card FILE` (repeatable) also reads FILE's plant card back: the `pumpsph.plant_info`
metadata record's JSON, the same document in the latched /pump/plant_info message (decoded by
mcap-ros2-support), and the `pumpsph.run_summary` record's real-time factor.
Exit 0 when every file is readable by both, every message decodes and every card checks."""
import json
import sys
from pathlib import Path

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader


def check_mcap(path: Path) -> int:
    n = 0
    topics = {}
    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        assert header.profile == "ros2", f"profile {header.profile!r}"
        for _schema, channel, _message, decoded in reader.iter_decoded_messages():
            topics[channel.topic] = topics.get(channel.topic, 0) + 1
            n += 1
            assert decoded is not None
        md = list(reader.iter_metadata())
    assert n > 0, "no messages"
    print(f"  mcap: {n} messages on {len(topics)} topics, metadata {[m.name for m in md]}")
    return n


def check_rosbags(path: Path) -> int:
    n = 0
    with AnyReader([path]) as r:
        for conn, _t, raw in r.messages():
            r.deserialize(raw, conn.msgtype)
            n += 1
    print(f"  rosbags: {n} messages")
    return n


def check_card(path: Path) -> None:
    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        md = {m.name: m.metadata for m in reader.iter_metadata()}
        topic = [d.data for _s, c, _m, d in reader.iter_decoded_messages(topics=["/pump/plant_info"])]
    card = json.loads(md["pumpsph.plant_info"]["json"])
    assert card["format"] == "pumpsph.plant_info/1", card.get("format")
    assert len(topic) == 1 and json.loads(topic[0]) == card, "the latched message is the record's card"
    assert card["particles"]["fluid"] > 0 and card["spacing_m"] > 0 and card["sound_speed_m_s"] > 0
    rtf = float(md["pumpsph.run_summary"]["real_time_factor"])
    assert rtf > 0, rtf
    fid = card["fidelity"]
    err = fid.get("error_vs_catalogue")
    print(f"  card: {card['scene']['name']} dp {card['spacing_m']} m, {card['particles']['fluid']} fluid particles, "
          f"fidelity {fid.get('study')} {err}, run real-time factor {rtf:.3g}")


def main(args):
    bad = 0
    cards = [args[i + 1] for i, a in enumerate(args) if a == "--card" and i + 1 < len(args)]
    args = [a for i, a in enumerate(args) if a != "--card" and (i == 0 or args[i - 1] != "--card")]
    for c in cards:
        print(f"{c} (plant card)")
        try:
            check_card(Path(c))
        except Exception as e:  # noqa: BLE001
            print(f"  FAIL: {type(e).__name__}: {e}")
            bad += 1
    for a in args:
        p = Path(a)
        print(p)
        try:
            files = sorted(p.glob("*.mcap")) if p.is_dir() else [p]
            n_mcap = sum(check_mcap(f) for f in files)
            n_rb = check_rosbags(p)
            assert n_mcap == n_rb, f"mcap {n_mcap} != rosbags {n_rb}"
        except Exception as e:  # noqa: BLE001
            print(f"  FAIL: {type(e).__name__}: {e}")
            bad += 1
    print("PASS" if bad == 0 else f"FAIL ({bad} files)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
