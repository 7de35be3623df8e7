//! The `.rrd` footer (one chunk manifest per store), built as Rerun's own encoder builds it, with
//! one difference in timing: a blueprint's manifest is built at the end on a thread of its own,
//! beside the recording's, instead of one after the other on the stream's forwarding thread. The
//! blueprint's chunks, sent at start-up, are only kept until then, so that its half of the
//! footer's cost is spent neither in the run nor on the run's critical end (`docs/performance.md`,
//! "Recording, round 7").

use std::io::Write;

use anyhow::Context as _;
use re_protos::external::prost::Message as _;
use re_protos::log_msg::v1alpha1 as proto;
use re_sorbet::ChunkBatch;
use rerun::external::arrow::array::RecordBatch;
use rerun::external::re_log_encoding::{
    Encodable as _, MessageHeader, MessageKind, RrdManifestBuilder, StreamFooter, ToTransport as _,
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

enum Manifest {
    /// A recording's: a row per chunk as it is written.
    Recording(Box<RrdManifestBuilder>),
    /// A blueprint's: its chunks as written (a blueprint is a few dozen small ones), indexed at
    /// the end.
    Blueprint(Vec<(RecordBatch, Placement)>),
}

/// The manifests of every store that has chunks, in the order the stores first sent one.
#[derive(Default)]
pub struct Footer {
    stores: Vec<(StoreId, Manifest)>,
}

impl Footer {
    /// Takes note of a message just written at `placement`.
    pub fn note(&mut self, msg: &LogMsg, placement: Placement) -> anyhow::Result<()> {
        if let LogMsg::ArrowMsg(store_id, arrow) = msg {
            match self.manifest(store_id) {
                Manifest::Recording(builder) => add_row(builder, &arrow.batch, placement)?,
                Manifest::Blueprint(chunks) => chunks.push((arrow.batch.clone(), placement)),
            }
        }
        Ok(())
    }

    fn manifest(&mut self, store_id: &StoreId) -> &mut Manifest {
        let i = match self.stores.iter().position(|(id, _)| id == store_id) {
            Some(i) => i,
            None => {
                let manifest = if store_id.is_blueprint() {
                    Manifest::Blueprint(Vec::new())
                } else {
                    Manifest::Recording(Box::default())
                };
                self.stores.push((store_id.clone(), manifest));
                self.stores.len() - 1
            }
        };
        &mut self.stores[i].1
    }

    /// Writes the end of the stream: the `End` message carrying the footer, then the stream
    /// footer that points at it. `written` is the stream's length so far, in bytes.
    pub fn write(self, written: u64, out: &mut impl Write) -> anyhow::Result<()> {
        let mut recordings = Vec::new();
        let mut blueprints = Vec::new();
        for (id, manifest) in self.stores {
            match manifest {
                Manifest::Recording(builder) => recordings.push((id, builder)),
                Manifest::Blueprint(chunks) => blueprints.push((id, chunks)),
            }
        }
        let encode_blueprints =
            || blueprints.iter().map(|(id, chunks)| encode_blueprint(id, chunks)).collect::<Vec<_>>();
        let (mut manifests, blueprint_manifests) = std::thread::scope(|scope| {
            let helper =
                std::thread::Builder::new().name("rrd-footer".into()).spawn_scoped(scope, encode_blueprints);
            let recording_manifests: Vec<_> = recordings
                .into_iter()
                .map(|(id, builder)| Ok(builder.build(id)?.to_transport(())?))
                .collect();
            let blueprint_manifests = match helper {
                Ok(helper) => helper
                    .join()
                    .unwrap_or_else(|_| vec![Err(anyhow::anyhow!("the footer's thread panicked"))]),
                // No thread to be had: here, after the recording's.
                Err(_) => encode_blueprints(),
            };
            (recording_manifests, blueprint_manifests)
        });
        manifests.extend(blueprint_manifests);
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
fn encode_blueprint(id: &StoreId, chunks: &[(RecordBatch, Placement)]) -> anyhow::Result<proto::RrdManifest> {
    let mut builder = RrdManifestBuilder::default();
    for (batch, placement) in chunks {
        add_row(&mut builder, batch, *placement)?;
    }
    Ok(builder.build(id.clone())?.to_transport(())?)
}

/// A chunk's row in its store's manifest: the chunk parsed as Rerun's encoder parses it.
fn add_row(
    builder: &mut RrdManifestBuilder,
    batch: &RecordBatch,
    placement: Placement,
) -> anyhow::Result<()> {
    let chunk = ChunkBatch::try_from(batch).context("a chunk Rerun cannot index")?;
    builder.append(&chunk, placement.span, placement.uncompressed_bytes)?;
    Ok(())
}
