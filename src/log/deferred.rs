//! Sinks that can be built before the run's inputs are checked, and touch nothing outside the
//! process until they are opened. The recording's stream and blueprint are then made while the
//! sensor tables are parsed, on a core that would be idle, and bad input still writes nothing.
//!
//! - [`RrdFile`]: an `.rrd` file as Rerun's own encoder writes it (stream header, message frames),
//!   each chunk encoded as its `to_transport` encodes it (compressed), and the footer with the
//!   chunk manifests (`footer.rs`), run on the stream's forwarding thread, into memory until
//!   opened, then into the file. It can start with a precomputed blueprint's messages
//!   (`precomputed.rs`). Unlike Rerun's `FileSink`, a write error is kept and reported at the end.
//! - [`Gate`]: holds messages for viewers that are connected only once opened.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::Duration;

use anyhow::Context as _;
use re_protos::log_msg::v1alpha1 as proto;
use re_sorbet::ChunkBatch;
use rerun::external::arrow::ipc::writer::StreamWriter;
use rerun::external::re_build_info::CrateVersion;
use rerun::external::re_log_encoding::{
    Compression, Encodable as _, EncodingOptions, MessageHeader, RRD_FOURCC, StreamHeader, ToTransport as _,
};
use rerun::log::LogMsg;
use rerun::sink::{LogSink, SinkFlushError};

use super::footer::{Footer, Placement};
use super::precomputed::PrecomputedBlueprint;

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Where the encoded bytes go.
enum Destination {
    Memory(Vec<u8>),
    File(BufWriter<File>),
    /// A write failed: the first error, kept for the end; nothing more is written.
    Failed(String),
}

/// The destination and how many bytes the stream has so far (the footer records offsets).
struct Output {
    dest: Destination,
    written: u64,
}

/// The writer: shared, so that the destination can change under it.
#[derive(Clone)]
struct Shared(Arc<Mutex<Output>>);

impl Shared {
    fn written(&self) -> u64 {
        lock(&self.0).written
    }
}

impl Write for Shared {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.write_all(buf)?;
        Ok(buf.len())
    }

    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        let mut out = lock(&self.0);
        let result = match &mut out.dest {
            Destination::Memory(bytes) => {
                bytes.extend_from_slice(buf);
                Ok(())
            }
            Destination::File(file) => file.write_all(buf),
            Destination::Failed(e) => Err(std::io::Error::other(e.clone())),
        };
        match &result {
            Ok(()) => out.written += buf.len() as u64,
            Err(e) if matches!(out.dest, Destination::File(_)) => {
                out.dest = Destination::Failed(e.to_string())
            }
            Err(_) => {}
        }
        result
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match &mut lock(&self.0).dest {
            Destination::File(file) => file.flush(),
            Destination::Memory(_) => Ok(()),
            Destination::Failed(e) => Err(std::io::Error::other(e.clone())),
        }
    }
}

/// The compression of every message: Rerun's default for files.
const OPTIONS: EncodingOptions = EncodingOptions::PROTOBUF_COMPRESSED;

/// The messages framed as Rerun's `Encoder` frames them (each behind its `MessageHeader`, after
/// the stream's header), and the footer they will end with. Rerun's encoder counts the bytes it
/// wrote itself, so it could not start after a precomputed blueprint's.
struct Writer {
    out: Shared,
    frame: Vec<u8>,
    footer: Footer,
}

impl Writer {
    fn append(&mut self, msg: &LogMsg) -> anyhow::Result<()> {
        let (transport, chunk) = match msg {
            LogMsg::ArrowMsg(store_id, arrow) => {
                let chunk = ChunkBatch::try_from(&arrow.batch).context("a chunk Rerun cannot index")?;
                (encode_chunk(store_id, arrow, &chunk)?, Some(chunk))
            }
            _ => (msg.to_transport(OPTIONS.compression)?, None),
        };
        self.frame.clear();
        transport.to_rrd_bytes(&mut self.frame)?;
        let header_bytes = MessageHeader::ENCODED_SIZE_BYTES as u64;
        let start = self.out.written() + header_bytes;
        self.out.write_all(&self.frame)?;
        let span = re_span::Span::from_start_len(start, self.frame.len() as u64 - header_bytes);
        self.footer.note(
            msg,
            chunk.as_ref(),
            Placement { span, uncompressed_bytes: transport.byte_size_uncompressed() },
        )
    }
}

/// A chunk's message as Rerun's `to_transport` encodes it (Arrow IPC, compressed as `OPTIONS`
/// say), from the chunk parsed once for it and for the footer: Rerun's parses it again only to
/// tell whether it is static, a fifth of a chunk's cost.
fn encode_chunk(
    store_id: &rerun::external::re_log_types::StoreId,
    arrow: &rerun::external::re_log_types::ArrowMsg,
    chunk: &ChunkBatch,
) -> anyhow::Result<proto::log_msg::Msg> {
    let mut ipc = Vec::new();
    let mut writer = StreamWriter::try_new(&mut ipc, arrow.batch.schema_ref().as_ref())?;
    writer.write(&arrow.batch)?;
    writer.finish()?;
    drop(writer);
    let uncompressed_size = ipc.len() as u64;
    let payload = match OPTIONS.compression {
        Compression::Off => ipc,
        Compression::LZ4 => lz4_flex::block::compress(&ipc),
    };
    Ok(proto::log_msg::Msg::ArrowMsg(proto::ArrowMsg {
        store_id: Some(store_id.clone().into()),
        chunk_id: Some(arrow.chunk_id.into()),
        compression: re_protos::common::v1alpha1::Compression::from(OPTIONS.compression) as i32,
        uncompressed_size,
        encoding: proto::Encoding::ArrowIpc as i32,
        payload: payload.into(),
        is_static: Some(chunk.is_static()),
    }))
}

/// An `.rrd` file written by Rerun's encoder, held in memory until [`RrdFileHandle::open`].
pub struct RrdFile {
    writer: Mutex<Option<Writer>>,
    out: Shared,
}

/// What the logger keeps of an [`RrdFile`] once the stream owns it.
#[derive(Clone)]
pub struct RrdFileHandle(Shared);

impl RrdFile {
    /// A file in memory, as the stream's sink and the logger's handle; with `blueprint`, its
    /// messages first (the stream then has no blueprint of its own).
    pub fn split(blueprint: Option<PrecomputedBlueprint>) -> anyhow::Result<(RrdFile, RrdFileHandle)> {
        let mut out =
            Shared(Arc::new(Mutex::new(Output { dest: Destination::Memory(Vec::new()), written: 0 })));
        out.write_all(&Self::stream_header()?)?;
        let mut footer = Footer::default();
        if let Some(blueprint) = blueprint {
            out.write_all(blueprint.messages)?;
            footer.add_complete(blueprint.manifest);
        }
        let writer = Writer { out: out.clone(), frame: Vec::new(), footer };
        Ok((RrdFile { writer: Mutex::new(Some(writer)), out: out.clone() }, RrdFileHandle(out)))
    }

    /// The stream header this build writes first.
    pub fn stream_header() -> anyhow::Result<Vec<u8>> {
        let mut bytes = Vec::new();
        StreamHeader { fourcc: RRD_FOURCC, version: CrateVersion::LOCAL.to_bytes(), options: OPTIONS }
            .to_rrd_bytes(&mut bytes)?;
        Ok(bytes)
    }

    fn fail(&self, e: impl std::fmt::Display) {
        let mut out = lock(&self.out.0);
        if !matches!(out.dest, Destination::Failed(_)) {
            out.dest = Destination::Failed(e.to_string());
        }
    }
}

impl RrdFileHandle {
    /// Creates the file and writes everything encoded so far; from now on it is written as it comes.
    pub fn open(&self, path: &Path) -> std::io::Result<()> {
        let mut out = lock(&self.0.0);
        if let Destination::Memory(bytes) = &out.dest {
            let mut file = BufWriter::new(File::create(path)?);
            file.write_all(bytes)?;
            out.dest = Destination::File(file);
        }
        Ok(())
    }

    pub fn is_open(&self) -> bool {
        !matches!(lock(&self.0.0).dest, Destination::Memory(_))
    }

    /// The first write error, if any.
    pub fn error(&self) -> Option<String> {
        match &lock(&self.0.0).dest {
            Destination::Failed(e) => Some(e.clone()),
            _ => None,
        }
    }
}

impl LogSink for RrdFile {
    fn send(&self, msg: LogMsg) {
        if let Some(Err(e)) = lock(&self.writer).as_mut().map(|writer| writer.append(&msg)) {
            self.fail(format!("{e:#}"));
        }
    }

    fn flush_blocking(&self, _timeout: Duration) -> Result<(), SinkFlushError> {
        if let Some(writer) = lock(&self.writer).as_mut() {
            writer.out.flush().map_err(|e| SinkFlushError::Failed { message: e.to_string() })?;
        }
        Ok(())
    }

    fn defers_finalization_to_shutdown(&self) -> bool {
        true
    }
}

impl Drop for RrdFile {
    /// Writes the footer (the chunk manifests) and the end of the stream, and flushes the file;
    /// a recording never opened is dropped from memory.
    fn drop(&mut self) {
        let Some(Writer { out: mut writer, footer, .. }) = lock(&self.writer).take() else {
            return;
        };
        let (opened, written) = {
            let out = lock(&self.out.0);
            (!matches!(out.dest, Destination::Memory(_)), out.written)
        };
        if !opened {
            return;
        }
        let result = footer.write(written, &mut writer).and_then(|()| Ok(writer.flush()?));
        if let Err(e) = result {
            self.fail(format!("{e:#}"));
        }
    }
}

/// Messages for viewers, held until they are connected.
pub struct Gate {
    state: Mutex<GateState>,
}

enum GateState {
    Holding(Vec<LogMsg>),
    Open(Vec<Box<dyn LogSink>>),
}

/// What the logger keeps of a [`Gate`] once the stream owns it.
#[derive(Clone)]
pub struct GateHandle(Arc<Gate>);

impl Gate {
    /// A gate, as the stream's sink and the logger's handle.
    pub fn split() -> (GateSink, GateHandle) {
        let gate = Arc::new(Gate { state: Mutex::new(GateState::Holding(Vec::new())) });
        (GateSink(gate.clone()), GateHandle(gate))
    }
}

impl GateHandle {
    /// Hands the held messages to `sinks`, then everything that comes.
    pub fn open(&self, sinks: Vec<Box<dyn LogSink>>) {
        let mut state = lock(&self.0.state);
        if let GateState::Holding(held) = &mut *state {
            let held = std::mem::take(held);
            for sink in &sinks {
                sink.send_all(held.clone());
            }
            *state = GateState::Open(sinks);
        }
    }
}

/// The stream's side of a [`Gate`].
pub struct GateSink(Arc<Gate>);

impl LogSink for GateSink {
    fn send(&self, msg: LogMsg) {
        match &mut *lock(&self.0.state) {
            GateState::Holding(held) => held.push(msg),
            GateState::Open(sinks) => {
                if let Some((last, rest)) = sinks.split_last() {
                    for sink in rest {
                        sink.send(msg.clone());
                    }
                    last.send(msg);
                }
            }
        }
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        match &*lock(&self.0.state) {
            GateState::Holding(_) => Ok(()),
            GateState::Open(sinks) => sinks.iter().try_for_each(|s| s.flush_blocking(timeout)),
        }
    }

    fn default_batcher_config(&self) -> rerun::log::ChunkBatcherConfig {
        // A viewer watching wants data as it comes.
        rerun::log::ChunkBatcherConfig::LOW_LATENCY
    }
}

impl Drop for GateSink {
    /// The viewers' sinks are dropped here, with the stream: each waits (a bounded time) for its
    /// viewer to take the last messages.
    fn drop(&mut self) {
        let state = std::mem::replace(&mut *lock(&self.0.state), GateState::Holding(Vec::new()));
        drop(state);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use re_protos::external::prost::Message as _;
    use rerun::external::re_log_encoding::{
        Decodable as _, Encoder, RrdFooter, StreamFooter, ToApplication as _,
    };

    /// A blueprint and a little of everything a recording has, as the stream sends them.
    fn messages() -> Vec<LogMsg> {
        let blueprint = crate::log::evolution_blueprint(&[], false);
        let (rec, storage) =
            rerun::RecordingStreamBuilder::new("neurogen-test").with_blueprint(blueprint).memory().unwrap();
        rec.log_static("world", &rerun::Points2D::new([[1.0, 2.0]]).with_radii([3.0])).unwrap();
        for step in 0..5 {
            rec.set_time_sequence("step", step);
            rec.log(
                "robot",
                &rerun::Ellipses2D::from_centers_and_half_sizes([[step as f32, 0.0]], [[2.0, 2.0]]),
            )
            .unwrap();
        }
        rec.send_columns(
            "fitness",
            [rerun::TimeColumn::new_sequence("generation", 0..3)],
            rerun::Scalars::new([0.1, 0.2, 0.3]).columns_of_unit_batches().unwrap(),
        )
        .unwrap();
        rec.flush_blocking().unwrap();
        storage.take()
    }

    /// The stream's messages and its footer, decoded.
    fn split(bytes: &[u8]) -> (&[u8], RrdFooter) {
        let end =
            StreamFooter::from_rrd_bytes(&bytes[bytes.len() - StreamFooter::ENCODED_SIZE_BYTES..]).unwrap();
        let span = end.entries[0].rrd_footer_byte_span_from_start_excluding_header;
        let (start, len) = (span.start as usize, span.len as usize);
        let footer = re_protos::log_msg::v1alpha1::RrdFooter::decode(&bytes[start..start + len]).unwrap();
        (&bytes[..start - MessageHeader::ENCODED_SIZE_BYTES], footer.to_application(()).unwrap())
    }

    #[test]
    fn the_file_is_the_one_rerun_s_own_encoder_writes() {
        let msgs = messages();
        let mut encoder = Encoder::new_eager(CrateVersion::LOCAL, OPTIONS, Vec::new()).unwrap();
        for msg in &msgs {
            encoder.append(msg).unwrap();
        }
        encoder.finish().unwrap();
        let theirs = encoder.into_inner().unwrap();

        let path = std::env::temp_dir().join(format!("neurogen-footer-test-{}.rrd", std::process::id()));
        let (sink, handle) = RrdFile::split(None).unwrap();
        handle.open(&path).unwrap();
        for msg in msgs {
            sink.send(msg);
        }
        drop(sink);
        assert_eq!(handle.error(), None);
        let ours = std::fs::read(&path).unwrap();
        let _ = std::fs::remove_file(&path);

        let (their_messages, their_footer) = split(&theirs);
        let (our_messages, our_footer) = split(&ours);
        assert_eq!(our_messages, their_messages);
        // A manifest for the recording and one for the blueprint, as Rerun's.
        assert_eq!(their_footer.manifests.len(), 2);
        assert_eq!(our_footer.manifests.len(), 2);
        for (store, theirs) in &their_footer.manifests {
            let ours = &our_footer.manifests[store];
            // The schema's field order is a hash map's, different from one build to the next.
            let fields = |m: &rerun::external::re_log_encoding::RawRrdManifest| {
                let mut fields: Vec<_> = m.sorbet_schema.fields().iter().cloned().collect();
                fields.sort_by(|a, b| a.name().cmp(b.name()));
                fields
            };
            assert_eq!(fields(ours), fields(theirs), "{store:?}");
            assert_eq!(ours.sorbet_schema_sha256, theirs.sorbet_schema_sha256, "{store:?}");
            assert_eq!(ours.data, theirs.data, "{store:?}");
        }
    }
}
