//! [`McapSink`]: the life cycle of one MCAP file (channels at creation, metadata and scenes at
//! `begin`, two messages a tick, the summary at `finish` or on drop) and the checks that keep
//! the file valid whatever the caller does.

use super::QUADCTL_VERSION;
use super::channel::Channel;
use super::event::EventMsg;
use super::file_error::in_file;
use super::log_time::time_ns;
use super::metadata::run_metadata;
use super::scene::{reference_path_scene, vehicle_scene};
use super::telemetry::TelemetryMsg;
use super::transform::Transform;
use super::{
    EVENT_SCHEMA_NAME, TELEMETRY_SCHEMA_NAME, TOPIC_EVENTS, TOPIC_REFERENCE_PATH, TOPIC_TELEMETRY,
    TOPIC_TF, TOPIC_VEHICLE,
};
use crate::events::AppliedEvent;
use crate::sink::{LogError, RunInfo, Sink, TickRecord};
use foxglove::messages::{FrameTransform, SceneUpdate};
use mcap::{Compression, WriteOptions, Writer};
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};

/// The channels of the file (`/events` once its first message is written).
#[derive(Clone, Copy)]
struct Channels {
    tf: Channel<FrameTransform>,
    telemetry: Channel<TelemetryMsg>,
    reference_path: Channel<SceneUpdate>,
    vehicle: Channel<SceneUpdate>,
    events: Option<Channel<EventMsg>>,
}

/// Writes a run to an MCAP file for Foxglove (see the [module docs](super) for the topics).
///
/// Life cycle: [`McapSink::create`] (or [`McapSink::new`] for any `Write + Seek`) writes the
/// header, schemas and channels; [`Sink::begin`] writes the metadata record and the two scene
/// updates; [`Sink::record`] writes `/tf` and `/telemetry`; [`Sink::finish`] writes the summary
/// (statistics, chunk and metadata indexes) and flushes.
///
/// A second `finish` is a no-op that returns `Ok(())`. `begin` or `record` after `finish` returns
/// [`LogError::Finished`]. Dropping an unfinished sink finishes it and ignores any error, so a run
/// that stops early (an error returned with `?`, a panic that unwinds) still leaves a valid file
/// with a summary; call `finish` yourself to see errors.
///
/// A `record` that fails validation ([`LogError::BadTime`], [`LogError::TimeWentBackwards`],
/// [`LogError::NotStarted`]) writes nothing, so the file stays valid. After an I/O error inside
/// the MCAP writer every later write fails too. The I/O errors of a sink made by
/// [`McapSink::create`] name the file and keep the operating system's message, e.g.
/// `log: MCAP: I/O error from writing, or reading a compression stream: /dev/full: No space left
/// on device (os error 28)`, whether they happen at `create`, mid-run or at `finish`.
///
/// # A run that is killed
///
/// A process killed before `finish` (SIGKILL, power loss) leaves a file without summary and
/// footer: the indexed readers (Foxglove's file open, `mcap.reader.make_reader(f).get_summary()`)
/// reject it, but every chunk that reached the disk is complete and CRC-checked, so a stream
/// reader still gets its messages, and `mcap recover` (the `mcap` CLI) rewrites it as a finished
/// file. See `crates/quadctl-sim/foxglove/README.md`.
pub struct McapSink<W: Write + Seek = BufWriter<File>> {
    /// The MCAP writer; `None` once finished.
    writer: Option<Writer<W>>,
    /// The underlying stream after `finish`, for [`McapSink::into_inner`].
    inner: Option<W>,
    channels: Channels,
    started: bool,
    /// Time of the last recorded tick [s], to check monotonicity.
    last_t: Option<f64>,
    /// Sequence number of the next tick (same for its `/tf` and `/telemetry` message).
    sequence: u32,
    /// The `/tf` message, rewritten every tick.
    tf: Transform,
    /// Reused serialization buffer.
    buf: Vec<u8>,
    /// The file written, named in I/O errors (`None` for a sink over any stream).
    path: Option<PathBuf>,
}

impl McapSink<BufWriter<File>> {
    /// Creates (or truncates) the file at `path` and writes the MCAP header, schemas and channels.
    /// Its I/O errors, now and later, name `path`.
    pub fn create(path: impl AsRef<Path>) -> Result<Self, LogError> {
        let path = path.as_ref();
        let file = File::create(path).map_err(|e| in_file(Some(path), e.into()))?;
        Self::named(BufWriter::new(file), path)
    }
}

impl<W: Write + Seek> McapSink<W> {
    /// Writes the MCAP header, schemas and channels to `writer` (any `Write + Seek`: a buffered
    /// file, a `Cursor<Vec<u8>>`).
    pub fn new(writer: W) -> Result<Self, LogError> {
        Self::start(writer, None)
    }

    /// [`McapSink::new`] whose I/O errors name `path` (the file behind `writer`).
    pub(crate) fn named(writer: W, path: &Path) -> Result<Self, LogError> {
        Self::start(writer, Some(path)).map_err(|e| in_file(Some(path), e))
    }

    fn start(writer: W, path: Option<&Path>) -> Result<Self, LogError> {
        let options = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            // Compress on the calling thread: batch runs already use every core.
            .compression_threads(0)
            .library(format!(
                "quadctl-sim/{QUADCTL_VERSION} {}",
                mcap::LIBRARY_IDENTIFIER
            ));
        let mut writer = options.create(writer)?;
        let channels = Channels {
            tf: Channel::add(&mut writer, TOPIC_TF, None)?,
            telemetry: Channel::add(&mut writer, TOPIC_TELEMETRY, Some(TELEMETRY_SCHEMA_NAME))?,
            reference_path: Channel::add(&mut writer, TOPIC_REFERENCE_PATH, None)?,
            vehicle: Channel::add(&mut writer, TOPIC_VEHICLE, None)?,
            events: None,
        };
        Ok(Self {
            writer: Some(writer),
            inner: None,
            channels,
            started: false,
            last_t: None,
            sequence: 0,
            tf: Transform::new(),
            buf: Vec::with_capacity(4096),
            path: path.map(Path::to_owned),
        })
    }

    /// True once [`Sink::finish`] has run (successfully or not).
    pub fn is_finished(&self) -> bool {
        self.writer.is_none()
    }

    /// Finishes the file if needed and returns the underlying stream (e.g. the `Cursor` whose
    /// bytes are the MCAP file).
    pub fn into_inner(mut self) -> Result<W, LogError> {
        self.finish()?;
        // `finish` always leaves the stream in `inner` when it had a writer to finish, and a sink
        // without a writer was finished before, which also left the stream there.
        self.inner.take().ok_or(LogError::Finished)
    }

    /// [`Sink::begin`]: the metadata record and the two scene updates.
    fn begin_run(&mut self, info: &RunInfo<'_>) -> Result<(), LogError> {
        let writer = self.writer.as_mut().ok_or(LogError::Finished)?;
        if self.started {
            return Err(LogError::AlreadyStarted);
        }
        self.started = true;
        writer.write_metadata(&run_metadata(info)?)?;
        let Channels {
            reference_path,
            vehicle,
            ..
        } = self.channels;
        let buf = &mut self.buf;
        reference_path.write(writer, buf, self.sequence, 0, &reference_path_scene(info))?;
        vehicle.write(
            writer,
            buf,
            self.sequence,
            0,
            &vehicle_scene(&info.vehicle.airframe),
        )
    }

    /// [`Sink::record`]: `/tf` and `/telemetry`.
    fn record_tick(&mut self, rec: &TickRecord<'_>) -> Result<(), LogError> {
        let writer = self.writer.as_mut().ok_or(LogError::Finished)?;
        if !self.started {
            return Err(LogError::NotStarted);
        }
        let log_time = time_ns(rec.t)?;
        if let Some(previous) = self.last_t
            && rec.t < previous
        {
            return Err(LogError::TimeWentBackwards { t: rec.t, previous });
        }
        self.last_t = Some(rec.t);
        let (channels, buf, sequence) = (self.channels, &mut self.buf, self.sequence);
        let tf = self.tf.set(log_time, rec.state);
        channels.tf.write(writer, buf, sequence, log_time, tf)?;
        let telemetry = TelemetryMsg::new(rec);
        channels
            .telemetry
            .write(writer, buf, sequence, log_time, &telemetry)?;
        self.sequence = sequence.wrapping_add(1);
        Ok(())
    }

    /// [`Sink::event`]: one `/events` message (the channel is added with the first one).
    fn write_event(&mut self, event: &AppliedEvent) -> Result<(), LogError> {
        let writer = self.writer.as_mut().ok_or(LogError::Finished)?;
        if !self.started {
            return Err(LogError::NotStarted);
        }
        let log_time = time_ns(event.t)?;
        let channel = match self.channels.events {
            Some(channel) => channel,
            None => {
                let channel = Channel::add(writer, TOPIC_EVENTS, Some(EVENT_SCHEMA_NAME))?;
                self.channels.events = Some(channel);
                channel
            }
        };
        let msg = EventMsg::new(event);
        channel.write(writer, &mut self.buf, self.sequence, log_time, &msg)
    }

    /// [`Sink::finish`]: the summary, the footer, a flush.
    fn finish_file(&mut self) -> Result<(), LogError> {
        let Some(mut writer) = self.writer.take() else {
            return Ok(());
        };
        let finished = writer.finish();
        // into_inner never panics, also after a failed finish; keep the stream either way.
        let mut inner = writer.into_inner();
        let flushed = inner.flush();
        self.inner = Some(inner);
        finished?;
        flushed?;
        Ok(())
    }
}

impl<W: Write + Seek> Sink for McapSink<W> {
    fn begin(&mut self, info: &RunInfo<'_>) -> Result<(), LogError> {
        self.begin_run(info)
            .map_err(|e| in_file(self.path.as_deref(), e))
    }

    fn record(&mut self, rec: &TickRecord<'_>) -> Result<(), LogError> {
        self.record_tick(rec)
            .map_err(|e| in_file(self.path.as_deref(), e))
    }

    fn event(&mut self, event: &AppliedEvent) -> Result<(), LogError> {
        self.write_event(event)
            .map_err(|e| in_file(self.path.as_deref(), e))
    }

    fn finish(&mut self) -> Result<(), LogError> {
        self.finish_file()
            .map_err(|e| in_file(self.path.as_deref(), e))
    }
}

impl<W: Write + Seek> Drop for McapSink<W> {
    fn drop(&mut self) {
        // Best effort: an unfinished file gets its summary; errors cannot be reported from drop.
        let _ = self.finish();
    }
}
