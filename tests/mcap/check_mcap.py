"""Check an MCAP file written by quadctl-sim's ``McapSink`` with the official ``mcap`` package.

Use from Python (pytest)::

    from check_mcap import check_file, McapCheckError   # with tests/mcap on sys.path
    counts = check_file("run.mcap")
    assert counts["topics"]["/telemetry"] == counts["topics"]["/tf"]

or from the shell (exit status 0 when every file passes, 1 when one fails, 2 on bad usage)::

    python tests/mcap/check_mcap.py run.mcap [more.mcap ...]

Requires the ``mcap``, ``mcap-protobuf-support`` (the published protobuf decoder) and ``jsonschema``
packages (all in the ``test`` extra of pyproject.toml).

Do not add an ``__init__.py`` to this folder: a regular package named ``mcap`` here would shadow
the ``mcap`` library for anything that has ``tests/`` on ``sys.path``.
"""

from __future__ import annotations

import copy
import json
import sys
from pathlib import Path
from typing import Any

import jsonschema
from mcap.reader import NonSeekingReader, make_reader
from mcap_protobuf.decoder import DecoderFactory

__all__ = ["McapCheckError", "check_file", "main"]

#: At most this many problems are listed in one error message.
MAX_PROBLEMS = 20


class McapCheckError(AssertionError):
    """A file failed one or more checks; ``problems`` lists them (at most ``MAX_PROBLEMS``)."""

    def __init__(self, path: str, problems: list[str]) -> None:
        self.path = path
        self.problems = problems
        super().__init__(f"{path}: " + "; ".join(problems))


def _allow_null_numbers(schema: Any) -> Any:
    """A copy of ``schema`` in which every ``"type": "number"`` also accepts ``null``."""
    if isinstance(schema, dict):
        out = {k: _allow_null_numbers(v) for k, v in schema.items()}
        if out.get("type") == "number":
            out["type"] = ["number", "null"]
        return out
    if isinstance(schema, list):
        return [_allow_null_numbers(v) for v in schema]
    return copy.deepcopy(schema)


def check_file(
    path: str | Path,
    *,
    allow_nonfinite: bool = False,
    validate_every: int = 1,
) -> dict[str, Any]:
    """Check the MCAP file at ``path`` and return what it holds.

    Checks, each of which raises :class:`McapCheckError` (an ``AssertionError``) when it fails:

    - the file has a summary section with a statistics record, and the header/footer, chunk CRCs
      and data-section CRC are valid (read twice: through the summary index, and linearly);
    - for every channel, the number of messages read equals the summary statistics'
      ``channel_message_counts`` (and the total equals ``message_count``), and the first and last
      log times equal ``message_start_time`` / ``message_end_time``;
    - log times are monotonic (non-decreasing) per channel in file order;
    - every channel has either message encoding ``json`` and a ``jsonschema`` schema that is
      itself a valid JSON Schema without ``$ref`` (Foxglove does not resolve it), or message
      encoding ``protobuf`` and a ``protobuf`` schema (a FileDescriptorSet, as Foxglove publishes
      its message types) that defines the message type it names;
    - every JSON message is UTF-8 JSON that validates against its channel's schema. The sink
      writes a non-finite number as ``null``; that fails validation unless
      ``allow_nonfinite=True``. Every protobuf message decodes as its schema's type.
      ``validate_every=n`` validates (or decodes) only every n-th message of each channel (all
      JSON messages are parsed).

    Returns a dict::

        {
          "path": str,
          "message_count": int,                 # all channels
          "topics": {topic: int},               # messages per topic
          "schemas": {topic: schema_name},
          "start_time": int, "end_time": int,   # log times [ns]
          "chunk_count": int,
          "compression": [str],                 # distinct chunk compressions, e.g. ["zstd"]
          "metadata": {name: {key: value}},     # e.g. metadata["quadctl.run"]["scenario"]
        }
    """
    if validate_every < 1:
        raise ValueError(f"validate_every must be >= 1, got {validate_every}")
    path = str(path)
    problems: list[str] = []

    def fail(message: str) -> None:
        if len(problems) < MAX_PROBLEMS:
            problems.append(message)

    def done() -> None:
        if problems:
            raise McapCheckError(path, problems)

    with open(path, "rb") as stream:
        reader = make_reader(stream, validate_crcs=True)
        try:
            summary = reader.get_summary()
        except Exception as e:  # the mcap package raises several types for a broken file
            raise McapCheckError(path, [f"summary unreadable: {e!r}"]) from e
        if summary is None:
            raise McapCheckError(path, ["no summary section"])
        stats = summary.statistics
        if stats is None:
            raise McapCheckError(path, ["summary has no statistics record"])
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        # Through the summary's chunk index, in file order (validates chunk CRCs).
        indexed = sum(1 for _ in reader.iter_messages(log_time_order=False))

    validators: dict[int, jsonschema.protocols.Validator] = {}
    decoders: dict[int, Any] = {}
    schema_names: dict[int, str] = {}
    protobuf = DecoderFactory()
    for channel_id, channel in summary.channels.items():
        schema_record = summary.schemas.get(channel.schema_id)
        if schema_record is None:
            fail(f"{channel.topic}: no schema (id {channel.schema_id})")
            continue
        schema_names[channel_id] = schema_record.name
        if channel.message_encoding == "protobuf":
            try:
                decoder = protobuf.decoder_for(channel.message_encoding, schema_record)
            except Exception as e:  # a FileDescriptorSet that does not parse or lacks the type
                fail(f"{channel.topic}: invalid protobuf schema {schema_record.name!r}: {e!r}")
                continue
            if decoder is None:
                fail(f"{channel.topic}: schema encoding {schema_record.encoding!r} for protobuf")
                continue
            decoders[channel_id] = decoder
            continue
        if channel.message_encoding != "json":
            fail(f"{channel.topic}: message encoding {channel.message_encoding!r}, "
                 "not 'json' or 'protobuf'")
            continue
        if schema_record.encoding != "jsonschema":
            fail(f"{channel.topic}: schema encoding {schema_record.encoding!r}")
            continue
        text = schema_record.data.decode("utf-8", errors="replace")
        if "$ref" in text:
            fail(f"{channel.topic}: schema uses $ref, which Foxglove does not resolve")
        try:
            schema = json.loads(text)
            if allow_nonfinite:
                schema = _allow_null_numbers(schema)
            cls = jsonschema.validators.validator_for(schema)
            cls.check_schema(schema)
            validators[channel_id] = cls(schema)
        except (ValueError, jsonschema.exceptions.SchemaError) as e:
            fail(f"{channel.topic}: invalid schema {schema_record.name!r}: {e}")
    done()

    counts: dict[int, int] = {cid: 0 for cid in summary.channels}
    last_time: dict[int, int] = {}
    first_time: int | None = None
    final_time: int | None = None
    with open(path, "rb") as stream:
        # Linearly, every record (validates the data-section CRC too).
        linear = NonSeekingReader(stream, validate_crcs=True)
        try:
            for _schema, channel, message in linear.iter_messages(log_time_order=False):
                cid = message.channel_id
                counts[cid] = counts.get(cid, 0) + 1
                t = message.log_time
                first_time = t if first_time is None else min(first_time, t)
                final_time = t if final_time is None else max(final_time, t)
                previous = last_time.get(cid)
                if previous is not None and t < previous:
                    fail(f"{channel.topic}: log time {t} ns after {previous} ns")
                last_time[cid] = t
                decoder = decoders.get(cid)
                if decoder is not None:
                    if (counts[cid] - 1) % validate_every == 0:
                        try:
                            decoder(message.data)
                        except Exception as e:  # google.protobuf's DecodeError, among others
                            fail(f"{channel.topic}: message {counts[cid]} does not decode as "
                                 f"{schema_names.get(cid)}: {e!r}")
                    continue
                try:
                    value = json.loads(message.data)
                except ValueError as e:
                    fail(f"{channel.topic}: message {counts[cid]} is not JSON: {e}")
                    continue
                validator = validators.get(cid)
                if validator is not None and (counts[cid] - 1) % validate_every == 0:
                    error = jsonschema.exceptions.best_match(validator.iter_errors(value))
                    if error is not None:
                        where = "/".join(str(p) for p in error.absolute_path)
                        fail(f"{channel.topic}: message {counts[cid]} at '{where}': "
                             f"{error.message}")
        except Exception as e:  # a truncated or corrupt data section
            fail(f"data section unreadable: {e!r}")
    done()

    total = sum(counts.values())
    if indexed != total:
        fail(f"{indexed} messages through the chunk index, {total} read linearly")
    if total != stats.message_count:
        fail(f"{total} messages read, statistics say {stats.message_count}")
    for cid, n in counts.items():
        expected = stats.channel_message_counts.get(cid, 0)
        if n != expected:
            topic = summary.channels[cid].topic if cid in summary.channels else f"#{cid}"
            fail(f"{topic}: {n} messages read, statistics say {expected}")
    if total and (first_time, final_time) != (stats.message_start_time, stats.message_end_time):
        fail(f"log times span [{first_time}, {final_time}] ns, statistics say "
             f"[{stats.message_start_time}, {stats.message_end_time}] ns")
    done()

    topics: dict[str, int] = {}
    for cid, n in counts.items():
        topic = summary.channels[cid].topic
        topics[topic] = topics.get(topic, 0) + n
    return {
        "path": path,
        "message_count": total,
        "topics": topics,
        "schemas": {summary.channels[cid].topic: name for cid, name in schema_names.items()},
        "start_time": stats.message_start_time,
        "end_time": stats.message_end_time,
        "chunk_count": len(summary.chunk_indexes),
        "compression": sorted({c.compression for c in summary.chunk_indexes}),
        "metadata": metadata,
    }


def main(argv: list[str] | None = None) -> int:
    """CLI: check every file given; print one line per file; 0 if all pass, 1 if any fails."""
    args = sys.argv[1:] if argv is None else argv
    allow_nonfinite = "--allow-nonfinite" in args
    files = [a for a in args if a != "--allow-nonfinite"]
    if not files or any(a.startswith("-") for a in files):
        print("usage: check_mcap.py [--allow-nonfinite] FILE.mcap...", file=sys.stderr)
        return 2
    status = 0
    for f in files:
        try:
            result = check_file(f, allow_nonfinite=allow_nonfinite)
        except (McapCheckError, OSError) as e:
            print(f"FAIL {e}")
            status = 1
            continue
        per_topic = ", ".join(f"{t}: {n}" for t, n in sorted(result["topics"].items()))
        print(f"OK {f}: {result['message_count']} messages ({per_topic})")
    return status


if __name__ == "__main__":
    sys.exit(main())
