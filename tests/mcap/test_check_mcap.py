"""Self-tests of check_mcap.check_file: it passes a good file and catches each kind of bad one.

Run with ``python -m pytest tests/mcap``. The files are written here with the ``mcap`` package's
own writer, so these tests need no Rust build. A file written by the Rust sink is checked when
``QUADCTL_MCAP_OUT`` names one (``cargo test -p quadctl-sim write_sample`` writes it).
"""

from __future__ import annotations

import json
import os
import struct
import sys
from pathlib import Path

import pytest
from google.protobuf import descriptor_pb2
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer
from mcap_protobuf.decoder import DecoderFactory

sys.path.insert(0, str(Path(__file__).resolve().parent))

from check_mcap import McapCheckError, check_file, main  # noqa: E402

SCHEMA = {
    "type": "object",
    "title": "test.Sample",
    "properties": {"t": {"type": "number"}, "flags": {"type": "integer", "minimum": 0}},
    "required": ["t", "flags"],
    "additionalProperties": False,
}


def write(path: Path, messages, *, schema=SCHEMA, finish: bool = True) -> Path:
    """Writes (topic, log_time, payload) messages; payload is a dict (JSON-encoded) or bytes."""
    with open(path, "wb") as stream:
        writer = Writer(stream, compression=CompressionType.ZSTD)
        writer.start()
        schema_id = writer.register_schema(
            name="test.Sample", encoding="jsonschema", data=json.dumps(schema).encode()
        )
        channels = {}
        for topic, log_time, payload in messages:
            if topic not in channels:
                channels[topic] = writer.register_channel(
                    topic=topic, message_encoding="json", schema_id=schema_id
                )
            data = payload if isinstance(payload, bytes) else json.dumps(payload).encode()
            writer.add_message(
                channel_id=channels[topic], log_time=log_time, publish_time=log_time, data=data
            )
        writer.add_metadata("quadctl.run", {"scenario": "unit"})
        if finish:
            writer.finish()
    return path


def point_descriptor_set() -> bytes:
    """A FileDescriptorSet of one protobuf type ``test.Point {double x = 1;}``, the form in which
    Foxglove publishes its message schemas."""
    fd = descriptor_pb2.FileDescriptorProto(name="test/point.proto", package="test", syntax="proto3")
    point = fd.message_type.add(name="Point")
    point.field.add(name="x", number=1, type=descriptor_pb2.FieldDescriptorProto.TYPE_DOUBLE,
                    label=descriptor_pb2.FieldDescriptorProto.LABEL_OPTIONAL)
    return descriptor_pb2.FileDescriptorSet(file=[fd]).SerializeToString()


def write_protobuf(path: Path, payloads: list[bytes], *, name: str = "test.Point") -> Path:
    """Writes one protobuf channel ``/p`` with the ``test.Point`` schema registered as ``name``."""
    with open(path, "wb") as stream:
        writer = Writer(stream, compression=CompressionType.ZSTD)
        writer.start()
        schema_id = writer.register_schema(name=name, encoding="protobuf", data=point_descriptor_set())
        channel = writer.register_channel(topic="/p", message_encoding="protobuf", schema_id=schema_id)
        for i, data in enumerate(payloads):
            writer.add_message(channel_id=channel, log_time=i, publish_time=i, data=data)
        writer.finish()
    return path


#: ``test.Point {x: 1.5}``: field 1, wire type 1 (64-bit), then the little-endian double.
POINT = b"\x09" + struct.pack("<d", 1.5)


def good_messages(n: int = 50):
    for i in range(n):
        yield ("/a", i * 1_000_000, {"t": i * 1e-3, "flags": 0})
        yield ("/b", i * 1_000_000, {"t": i * 1e-3, "flags": i % 4})


def test_a_good_file_passes_and_reports_counts(tmp_path):
    result = check_file(write(tmp_path / "good.mcap", good_messages(50)))
    assert result["topics"] == {"/a": 50, "/b": 50}
    assert result["message_count"] == 100
    assert result["schemas"] == {"/a": "test.Sample", "/b": "test.Sample"}
    assert (result["start_time"], result["end_time"]) == (0, 49_000_000)
    assert result["compression"] == ["zstd"]
    assert result["metadata"]["quadctl.run"] == {"scenario": "unit"}


def test_an_unfinished_file_has_no_summary(tmp_path):
    path = write(tmp_path / "unfinished.mcap", good_messages(5), finish=False)
    with pytest.raises(McapCheckError, match="summary"):
        check_file(path)


def test_a_truncated_file_fails(tmp_path):
    path = write(tmp_path / "full.mcap", good_messages(200))
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(McapCheckError):
        check_file(cut)


def test_time_going_backwards_is_caught(tmp_path):
    messages = list(good_messages(5)) + [("/a", 1_000_000, {"t": 1e-3, "flags": 0})]
    with pytest.raises(McapCheckError, match="log time 1000000 ns after 4000000 ns"):
        check_file(write(tmp_path / "backwards.mcap", messages))


def test_a_message_off_its_schema_is_caught(tmp_path):
    messages = list(good_messages(3)) + [("/b", 9_000_000, {"t": 0.009, "flags": 0, "x": 1})]
    with pytest.raises(McapCheckError, match="message 4"):
        check_file(write(tmp_path / "extra.mcap", messages))


def test_a_null_number_fails_unless_nonfinite_is_allowed(tmp_path):
    messages = list(good_messages(3)) + [("/a", 9_000_000, {"t": None, "flags": 0})]
    path = write(tmp_path / "null.mcap", messages)
    with pytest.raises(McapCheckError, match="None is not of type 'number'"):
        check_file(path)
    assert check_file(path, allow_nonfinite=True)["topics"]["/a"] == 4


def test_invalid_json_is_caught(tmp_path):
    messages = list(good_messages(2)) + [("/a", 5_000_000, b"{not json")]
    with pytest.raises(McapCheckError, match="not JSON"):
        check_file(write(tmp_path / "junk.mcap", messages))


def test_a_schema_with_ref_is_caught(tmp_path):
    schema = {"type": "object", "properties": {"t": {"$ref": "#/$defs/n"}},
              "$defs": {"n": {"type": "number"}}}
    with pytest.raises(McapCheckError, match=r"\$ref"):
        check_file(write(tmp_path / "ref.mcap", [("/a", 0, {"t": 1.0})], schema=schema))


def test_protobuf_messages_decode_with_the_published_decoder(tmp_path):
    result = check_file(write_protobuf(tmp_path / "pb.mcap", [POINT] * 5))
    assert result["topics"] == {"/p": 5}
    assert result["schemas"] == {"/p": "test.Point"}


def test_a_protobuf_message_that_does_not_decode_is_caught(tmp_path):
    # Field 2 as a length-delimited record of 255 bytes, with none following: truncated.
    path = write_protobuf(tmp_path / "bad.mcap", [POINT, b"\x12\xff"])
    with pytest.raises(McapCheckError, match="message 2 does not decode as test.Point"):
        check_file(path)


def test_a_protobuf_schema_without_its_type_is_caught(tmp_path):
    path = write_protobuf(tmp_path / "noname.mcap", [POINT], name="test.Missing")
    with pytest.raises(McapCheckError, match="invalid protobuf schema 'test.Missing'"):
        check_file(path)


def test_cli_exit_status(tmp_path, capsys):
    good = write(tmp_path / "good.mcap", good_messages(3))
    bad = write(tmp_path / "bad.mcap", good_messages(3), finish=False)
    assert main([str(good)]) == 0
    assert main([str(good), str(bad)]) == 1
    assert main([]) == 2
    out = capsys.readouterr().out
    assert f"OK {good}" in out and f"FAIL {bad}" in out


def test_the_rust_sinks_file_passes(tmp_path):
    # The file named by QUADCTL_MCAP_OUT when set, else one that the Rust McapSink writes through
    # the installed package (a 1 s circle: every topic, metadata and schema).
    path = os.environ.get("QUADCTL_MCAP_OUT")
    if path is None:
        quadctl = pytest.importorskip("quadctl")
        path = tmp_path / "circle.mcap"
        quadctl.simulate("circle", duration=1.0).to_mcap(path)
    result = check_file(path, validate_every=10)
    topics = result["topics"]
    assert topics["/tf"] == topics["/telemetry"] > 0
    assert topics["/reference_path"] == topics["/vehicle"] == 1
    assert result["schemas"]["/tf"] == "foxglove.FrameTransform"
    assert result["schemas"]["/reference_path"] == result["schemas"]["/vehicle"] == "foxglove.SceneUpdate"
    assert result["schemas"]["/telemetry"] == "quadctl.Telemetry"
    assert result["metadata"]["quadctl.run"]["quadctl_version"]
    # Foxglove's messages, read back with the published protobuf decoder.
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        decoded = reader.iter_decoded_messages(topics=["/tf", "/vehicle"])
        by_topic: dict[str, list] = {}
        for _, channel, _, proto in decoded:
            by_topic.setdefault(channel.topic, []).append(proto)
    first = by_topic["/tf"][0]
    assert (first.parent_frame_id, first.child_frame_id) == ("world", "body")
    vehicle = by_topic["/vehicle"][0].entities[0]
    assert vehicle.frame_id == "body" and vehicle.frame_locked
    assert len(vehicle.cylinders) == 4
