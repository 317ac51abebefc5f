//! I/O errors that name the file: the operating system's message alone ("No space left on
//! device") does not say which file of a batch failed.

use crate::sink::LogError;
use mcap::McapError;
use std::path::Path;

/// `e` with the file's name put in front of the operating system's message of an I/O error
/// (also one inside the MCAP writer), so that a message names both; other errors unchanged.
pub(super) fn in_file(path: Option<&Path>, e: LogError) -> LogError {
    let Some(path) = path else {
        return e;
    };
    let named =
        |io: std::io::Error| std::io::Error::new(io.kind(), format!("{}: {io}", path.display()));
    match e {
        LogError::Io(io) => LogError::Io(named(io)),
        LogError::Mcap(McapError::Io(io)) => LogError::Mcap(McapError::Io(named(io))),
        other => other,
    }
}

/// A protobuf message that did not fit its buffer. The sink encodes into a growing `Vec<u8>`,
/// which always has room, so this reports memory that ran out.
impl From<prost::EncodeError> for LogError {
    fn from(e: prost::EncodeError) -> Self {
        LogError::Io(std::io::Error::new(std::io::ErrorKind::OutOfMemory, e))
    }
}
