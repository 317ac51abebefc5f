"""Recover an MCAP file whose writer was killed (SIGKILL, power loss) before it wrote the summary
and footer: copies every record a stream reader gets up to the cut into a new, finished file.

    python crates/quadctl-sim/foxglove/recover_mcap.py killed.mcap recovered.mcap

Needs `pip install mcap`. The killed file's last chunk is cut short (its length field still holds
the writer's placeholder); everything before it is complete and CRC-checked, so only the ticks of
that last chunk (at most 1 MB of messages before compression) are lost. A run stopped by Ctrl-C
needs none of this: quadctl finishes the file.
"""

from __future__ import annotations

import struct
import sys

from mcap.exceptions import McapError
from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer


def recover(src: str, dst: str) -> int:
    """Copies schemas, channels, metadata and messages of ``src`` up to the first broken record
    into ``dst``, a finished MCAP file. Returns the number of messages copied."""
    schemas: dict[int, int] = {0: 0}  # old id -> new id (0: no schema)
    channels: dict[int, int] = {}
    messages = 0
    with open(src, "rb") as f, open(dst, "wb") as out:
        writer = Writer(out, compression=CompressionType.ZSTD)
        writer.start(library="quadctl recover_mcap.py")
        try:
            for record in StreamReader(f).records:
                if isinstance(record, Schema):
                    schemas[record.id] = writer.register_schema(record.name, record.encoding, record.data)
                elif isinstance(record, Channel):
                    channels[record.id] = writer.register_channel(
                        record.topic, record.message_encoding, schemas[record.schema_id], record.metadata
                    )
                elif isinstance(record, Metadata):
                    writer.add_metadata(record.name, record.metadata)
                elif isinstance(record, Message):
                    writer.add_message(
                        channels[record.channel_id], record.log_time, record.data, record.publish_time, record.sequence
                    )
                    messages += 1
        except (McapError, struct.error) as e:  # the record the kill cut short (or the end of the file)
            print(f"{src}: stopped at the cut ({e})", file=sys.stderr)
        writer.finish()
    return messages


def main(argv: list[str]) -> int:
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    n = recover(argv[1], argv[2])
    print(f"{n} messages -> {argv[2]}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
