//! The `.rrd` footer (one chunk manifest per store), built as Rerun's own encoder builds it, with
//! different timing: the run's end waits for as little as can be. A blueprint's manifest is built
//! as soon as the blueprint is complete (its activation command), on a thread of its own; a
//! recording's rows are added as its chunks are written, and at the end its two halves (the
//! schema of every column with its hash, and the rows) are finished on two threads at once
//! (`docs/performance.md`, "Recording, round 8").

use std::io::Write;
use std::sync::{Mutex, PoisonError};
use std::thread::JoinHandle;

use anyhow::Context as _;
use re_protos::common::v1alpha1 as common;
use re_protos::external::prost::Message as _;
use re_protos::log_msg::v1alpha1 as proto;
use re_sorbet::{ChunkBatch, SchemaBuilder};
use rerun::external::arrow::datatypes::Schema;
use rerun::external::arrow::ipc::writer::StreamWriter;
use rerun::external::re_log_encoding::{
    Encodable as _, MessageHeader, MessageKind, RrdManifestBuilder, StreamFooter,
};
use rerun::external::re_log_types::StoreId;
use rerun::log::LogMsg;

/// Where a chunk is in the file (its message, excluding the message header) and its size before
/// compression: what a manifest row records besides the chunk's own contents.
#[derive(Clone, Copy)]
pub struct Placement {
    pub span: re_span::Span<u64>,
    pub uncompressed_bytes: u64,
}

/// A store's manifest so far: the rows, one per chunk, and the schema of every column the chunks
/// have. Rerun's builder keeps the schema too, but can only finish both on one thread.
#[derive(Default)]
struct Rows {
    rows: RrdManifestBuilder,
    schema: SchemaBuilder,
}

impl Rows {
    /// A chunk's row: the chunk parsed as Rerun's encoder parses it.
    fn add(&mut self, chunk: &ChunkBatch, placement: Placement) -> anyhow::Result<()> {
        self.rows.append(chunk, placement.span, placement.uncompressed_bytes)?;
        self.schema.add_chunk(chunk);
        Ok(())
    }

    /// The manifest, encoded for the footer: what `RrdManifestBuilder::build` and its
    /// `to_transport` give, the schema half on a second thread (it falls back to this one).
    fn finish(self, id: StoreId) -> anyhow::Result<proto::RrdManifest> {
        let Rows { rows, schema } = self;
        let schema = Mutex::new(Some(schema));
        let schema_half = || encode_schema(schema.lock().unwrap_or_else(PoisonError::into_inner).take());
        let (schema, data) = std::thread::scope(|scope| {
            let helper =
                std::thread::Builder::new().name("rrd-footer".into()).spawn_scoped(scope, schema_half);
            let data = rows.into_record_batch().map(common::DataframePart::from);
            let schema = match helper {
                Ok(helper) => {
                    helper.join().unwrap_or_else(|_| Err(anyhow::anyhow!("the footer's thread panicked")))
                }
                Err(_) => schema_half(),
            };
            (schema, data)
        });
        let (schema, sha256) = schema?;
        Ok(proto::RrdManifest {
            store_id: Some(id.into()),
            sorbet_schema: Some(schema),
            sorbet_schema_sha256: Some(sha256.to_vec().into()),
            data: Some(data?),
        })
    }
}

/// The schema half of a manifest: the store's schema and its hash, as `RrdManifestBuilder::build`
/// makes them (without top-level metadata), with the fields in the order the hash takes them
/// (`RawRrdManifest::compute_sorbet_schema_sha256`: sorted, the schema's IPC message alone), so
/// that the schema is encoded once for both.
fn encode_schema(schema: Option<SchemaBuilder>) -> anyhow::Result<(common::Schema, [u8; 32])> {
    use sha2::Digest as _;

    let mut fields = schema.context("the manifest's schema was taken twice")?.build();
    fields.sort();
    let schema = Schema::new_with_metadata(fields, Default::default());
    let mut ipc = Vec::new();
    let mut writer = StreamWriter::try_new(&mut ipc, &schema)?;
    let sha256: [u8; 32] = sha2::Sha256::digest(writer.get_ref().as_slice()).into();
    writer.finish()?;
    drop(writer);
    Ok((common::Schema { arrow_schema: Some(ipc.into()) }, sha256))
}

/// A blueprint's manifest, built on its own thread from the chunks it has when complete.
struct Early {
    chunks: usize,
    thread: JoinHandle<anyhow::Result<proto::RrdManifest>>,
}

enum Manifest {
    /// A recording's: a row per chunk as it is written.
    Recording(Box<Rows>),
    /// A blueprint's: its chunks as written and parsed (a few dozen small ones), indexed once it
    /// is complete.
    Blueprint { chunks: Vec<(ChunkBatch, Placement)>, early: Option<Early> },
}

/// The manifests of every store that has chunks, in the order the stores first sent one, after
/// those given complete.
#[derive(Default)]
pub struct Footer {
    complete: Vec<proto::RrdManifest>,
    stores: Vec<(StoreId, Manifest)>,
}

impl Footer {
    /// A store's manifest as it will be written: a precomputed blueprint's.
    pub fn add_complete(&mut self, manifest: proto::RrdManifest) {
        self.complete.push(manifest);
    }

    /// Takes note of a message just written at `placement`; `chunk` is its chunk, parsed.
    pub fn note(
        &mut self,
        msg: &LogMsg,
        chunk: Option<&ChunkBatch>,
        placement: Placement,
    ) -> anyhow::Result<()> {
        match msg {
            LogMsg::ArrowMsg(store_id, arrow) => {
                let parsed;
                let chunk = match chunk {
                    Some(chunk) => chunk,
                    None => {
                        parsed = ChunkBatch::try_from(&arrow.batch).context("a chunk Rerun cannot index")?;
                        &parsed
                    }
                };
                match self.manifest(store_id) {
                    Manifest::Recording(rows) => rows.add(chunk, placement)?,
                    Manifest::Blueprint { chunks, .. } => chunks.push((chunk.clone(), placement)),
                }
            }
            LogMsg::BlueprintActivationCommand(command) => self.index_early(&command.blueprint_id),
            LogMsg::SetStoreInfo(_) => {}
        }
        Ok(())
    }

    fn manifest(&mut self, store_id: &StoreId) -> &mut Manifest {
        let i = match self.stores.iter().position(|(id, _)| id == store_id) {
            Some(i) => i,
            None => {
                let manifest = if store_id.is_blueprint() {
                    Manifest::Blueprint { chunks: Vec::new(), early: None }
                } else {
                    Manifest::Recording(Box::default())
                };
                self.stores.push((store_id.clone(), manifest));
                self.stores.len() - 1
            }
        };
        &mut self.stores[i].1
    }

    /// A blueprint is complete: its manifest is built now, on a thread that takes only idle CPU
    /// (it inherits the logger's priority), rather than at the run's end.
    fn index_early(&mut self, blueprint_id: &StoreId) {
        let Some((_, Manifest::Blueprint { chunks, early })) =
            self.stores.iter_mut().find(|(id, _)| id == blueprint_id)
        else {
            return;
        };
        let (id, snapshot) = (blueprint_id.clone(), chunks.clone());
        let count = snapshot.len();
        let thread = std::thread::Builder::new()
            .name("rrd-blueprint-footer".into())
            .spawn(move || encode_blueprint(id, &snapshot));
        // No thread to be had: it is built at the end.
        *early = thread.ok().map(|thread| Early { chunks: count, thread });
    }

    /// Writes the end of the stream: the `End` message carrying the footer, then the stream
    /// footer that points at it. `written` is the stream's length so far, in bytes.
    pub fn write(self, written: u64, out: &mut impl Write) -> anyhow::Result<()> {
        let mut manifests: Vec<anyhow::Result<proto::RrdManifest>> =
            self.complete.into_iter().map(Ok).collect();
        let mut blueprints = Vec::new();
        for (id, manifest) in self.stores {
            match manifest {
                Manifest::Recording(rows) => manifests.push(rows.finish(id)),
                Manifest::Blueprint { chunks, early } => blueprints.push((id, chunks, early)),
            }
        }
        for (id, chunks, early) in blueprints {
            let early = early.map(|e| (e.chunks, e.thread.join()));
            manifests.push(match early {
                Some((count, Ok(manifest))) if count == chunks.len() => manifest,
                // Chunks came after the activation, or the thread panicked: built again, whole.
                _ => encode_blueprint(id, &chunks),
            });
        }
        let footer = proto::RrdFooter { manifests: manifests.into_iter().collect::<anyhow::Result<_>>()? };
        let mut bytes = Vec::new();
        MessageHeader { kind: MessageKind::End, len: footer.encoded_len() as u64 }
            .to_rrd_bytes(&mut bytes)?;
        let footer_start = written + bytes.len() as u64;
        let mut footer_bytes = Vec::new();
        footer.to_rrd_bytes(&mut footer_bytes)?;
        bytes.extend_from_slice(&footer_bytes);
        StreamFooter::from_rrd_footer_bytes(footer_start, &footer_bytes).to_rrd_bytes(&mut bytes)?;
        out.write_all(&bytes)?;
        Ok(())
    }
}

/// A blueprint's manifest, encoded for the footer.
fn encode_blueprint(id: StoreId, chunks: &[(ChunkBatch, Placement)]) -> anyhow::Result<proto::RrdManifest> {
    let mut rows = Rows::default();
    for (chunk, placement) in chunks {
        rows.add(chunk, *placement)?;
    }
    rows.finish(id)
}
