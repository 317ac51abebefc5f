//! One MCAP channel per message type: the type's schema (Foxglove's published protobuf schema,
//! or the JSON Schema generated from one of quadctl's types), its message encoding, and the
//! write of one message through a reused buffer.

use crate::sink::LogError;
use foxglove::Encode;
use mcap::Writer;
use mcap::records::MessageHeader;
use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::marker::PhantomData;

/// A channel of the file that carries messages of type `T`.
pub(super) struct Channel<T> {
    id: u16,
    message: PhantomData<fn(&T)>,
}

// Copy whatever `T` is (the derives would ask `T: Copy`).
impl<T> Clone for Channel<T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<T> Copy for Channel<T> {}

impl<T: Encode> Channel<T>
where
    LogError: From<T::Error>,
{
    /// Adds `T`'s schema, under `name` or else the name it is published under, and a channel on
    /// `topic` with `T`'s message encoding. An identical schema already in the file is reused
    /// (the MCAP writer deduplicates it).
    pub(super) fn add<W: Write + Seek>(
        writer: &mut Writer<W>,
        topic: &str,
        name: Option<&str>,
    ) -> Result<Self, LogError> {
        let schema_id = match T::get_schema() {
            Some(schema) => {
                let name = name.unwrap_or(&schema.name);
                writer.add_schema(name, &schema.encoding, &schema.data)?
            }
            // Schema id 0: a channel without a schema (MCAP's convention).
            None => 0,
        };
        let encoding = T::get_message_encoding();
        let id = writer.add_channel(schema_id, topic, &encoding, &BTreeMap::new())?;
        Ok(Self {
            id,
            message: PhantomData,
        })
    }

    /// Encodes `msg` into `buf` (cleared first) and writes it at `log_time` [ns], which is also
    /// its publish time.
    pub(super) fn write<W: Write + Seek>(
        self,
        writer: &mut Writer<W>,
        buf: &mut Vec<u8>,
        sequence: u32,
        log_time: u64,
        msg: &T,
    ) -> Result<(), LogError> {
        buf.clear();
        msg.encode(buf)?;
        let header = MessageHeader {
            channel_id: self.id,
            sequence,
            log_time,
            publish_time: log_time,
        };
        writer.write_to_known_channel(&header, buf)?;
        Ok(())
    }
}
