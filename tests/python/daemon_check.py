#!/usr/bin/env python3
"""Independent check of a recorded packmap session with the Python `mcap` package (recording.md §5
"Python in CI"; tests/daemon_*.rs call it).

usage: daemon_check.py [--tee FILE] [--prefix] [--part FILE] SEGMENT.mcap...

For every finished segment: it opens with make_reader (a SeekingReader), the summary's message count
equals the messages iterated, all 16 channels (recording.md §1.1) and the session/sensors metadata are present, and every
JSON message passes its channel's JSON Schema (Draft 2020-12). Across segments: per-channel sequences
continue without a hole. With --tee: the concatenated /novatel/raw payloads equal the tee file
(--prefix: are a byte-exact prefix of it). With --part: the unfinished file is streamed with
NonSeekingReader inside try/except and the number of messages read before it fails is reported.

Prints one JSON object: per-topic counts, raw bytes, zero-length raw messages, the camera mark
numbers, the raw bytes before each zero-length message, the last raw log_time, and (with --part) part_messages.
Exits 1 with a message on the first violation.
"""

import json
import sys
from pathlib import Path

import jsonschema
from mcap.reader import NonSeekingReader, make_reader

RAW = "/novatel/raw"
TOPICS = 16  # recording.md §1.1: ids 1–16, the INS topics 13–16 included


def fail(message):
    print(f"daemon_check: {message}", file=sys.stderr)
    sys.exit(1)


def part_messages(path):
    count = 0
    with open(path, "rb") as f:
        try:
            for _schema, _channel, _message in NonSeekingReader(f).iter_messages(log_time_order=False):
                count += 1
        except Exception:  # the open chunk at the end of a killed segment
            pass
    return count


def main():
    args = sys.argv[1:]
    tee, prefix, part = None, False, None
    segments = []
    while args:
        a = args.pop(0)
        if a == "--tee":
            tee = Path(args.pop(0)).read_bytes()
        elif a == "--prefix":
            prefix = True
        elif a == "--part":
            part = args.pop(0)
        else:
            segments.append(Path(a))
    counts = {}
    raw = bytearray()
    raw_before_gaps = []
    zero_length = 0
    raw_last_log_time = None
    marks = []
    last_sequence = {}
    validators = {}
    for seg in segments:
        with open(seg, "rb") as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            if summary is None or summary.statistics is None:
                fail(f"{seg}: no summary statistics")
            if len(summary.channels) != TOPICS:
                fail(f"{seg}: {len(summary.channels)} channels, expected {TOPICS}")
            names = {m.name for m in reader.iter_metadata()}
            for wanted in ("session", "sensors"):
                if wanted not in names:
                    fail(f"{seg}: no {wanted} metadata")
            iterated = 0
            for schema, channel, message in reader.iter_messages(log_time_order=False):
                iterated += 1
                topic = channel.topic
                counts[topic] = counts.get(topic, 0) + 1
                prev = last_sequence.get(topic)
                if prev is not None and message.sequence != prev + 1:
                    fail(f"{seg}: {topic} sequence {message.sequence} after {prev}")
                last_sequence[topic] = message.sequence
                if topic == RAW:
                    raw_last_log_time = max(raw_last_log_time or 0, message.log_time)
                    if len(message.data) == 0:
                        zero_length += 1
                        raw_before_gaps.append(len(raw))
                    raw += message.data
                    continue
                record = json.loads(message.data)
                if schema.id not in validators:
                    validators[schema.id] = jsonschema.Draft202012Validator(json.loads(schema.data))
                errors = list(validators[schema.id].iter_errors(record))
                if errors:
                    fail(f"{seg}: {topic} #{message.sequence}: {errors[0].message}")
                if topic == "/camera/mark":
                    marks.append(record["mark_number"])
            if iterated != summary.statistics.message_count:
                fail(f"{seg}: iterated {iterated} messages, summary says {summary.statistics.message_count}")
    if tee is not None:
        if prefix:
            if bytes(raw) != tee[: len(raw)]:
                at = next(i for i in range(len(raw)) if raw[i] != tee[i])
                fail(f"raw is not a prefix of the tee: first difference at byte {at}")
        elif bytes(raw) != tee:
            n = min(len(raw), len(tee))
            at = next((i for i in range(n) if raw[i] != tee[i]), n)
            fail(f"raw ({len(raw)} bytes) differs from the tee ({len(tee)} bytes) at byte {at}")
    out = {
        "counts": counts,
        "raw_bytes": len(raw),
        "zero_length_raw": zero_length,
        "raw_before_gaps": raw_before_gaps,
        "marks": marks,
        "raw_last_log_time": raw_last_log_time,
    }
    if part is not None:
        out["part_messages"] = part_messages(part)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
