//! The `.rrd` footer (one chunk manifest per store), built as Rerun's own encoder builds it, with
//! one difference in timing: a blueprint's manifest is built and encoded as soon as the blueprint
//! is whole (its activation command, sent at start-up while the sensor tables are parsed), not
//! after the run's last chunk. The blueprint's half of the footer's cost then leaves the end of
//! the run, where the command waits for it (`docs/performance.md`, "Recording, round 7").

use std::io::Write;

use anyhow::Context as _;
use re_protos::external::prost::Message as _;
use re_protos::log_msg::v1alpha1 as proto;
use re_sorbet::ChunkBatch;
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
    /// A recording's: a row per chunk as it is written, built at the end.
    Recording(RrdManifestBuilder),
    /// A blueprint's: its chunks kept (a blueprint is a few dozen small ones) and its manifest
    /// encoded once the blueprint is whole; built again at the end if chunks came after that.
    Blueprint { chunks: Vec<(ChunkBatch, Placement)>, encoded: Option<proto::RrdManifest> },
}

/// The manifests of every store that has chunks, in the order the stores first sent one.
#[derive(Default)]
pub struct Footer {
    stores: Vec<(StoreId, Manifest)>,
}

impl Footer {
    /// Takes note of a message just written at `placement`.
    pub fn note(&mut self, msg: &LogMsg, placement: Placement) -> anyhow::Result<()> {
        match msg {
            LogMsg::ArrowMsg(store_id, arrow) => {
                let chunk = ChunkBatch::try_from(&arrow.batch).context("a chunk Rerun cannot index")?;
                match self.manifest(store_id) {
                    Manifest::Recording(builder) => {
                        builder.append(&chunk, placement.span, placement.uncompressed_bytes)?
                    }
                    Manifest::Blueprint { chunks, encoded } => {
                        chunks.push((chunk, placement));
                        *encoded = None;
                    }
                }
            }
            LogMsg::BlueprintActivationCommand(cmd) => {
                let store = self.stores.iter_mut().find(|(id, _)| *id == cmd.blueprint_id);
                if let Some((id, Manifest::Blueprint { chunks, encoded: encoded @ None })) = store {
                    *encoded = Some(encode_blueprint(id, chunks)?);
                }
            }
            LogMsg::SetStoreInfo(_) => {}
        }
        Ok(())
    }

    fn manifest(&mut self, store_id: &StoreId) -> &mut Manifest {
        let i = match self.stores.iter().position(|(id, _)| id == store_id) {
            Some(i) => i,
            None => {
                let manifest = if store_id.is_blueprint() {
                    Manifest::Blueprint { chunks: Vec::new(), encoded: None }
                } else {
                    Manifest::Recording(RrdManifestBuilder::default())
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
        let mut manifests = Vec::with_capacity(self.stores.len());
        for (id, manifest) in self.stores {
            manifests.push(match manifest {
                Manifest::Recording(builder) => builder.build(id)?.to_transport(())?,
                Manifest::Blueprint { encoded: Some(encoded), .. } => encoded,
                Manifest::Blueprint { chunks, encoded: None } => encode_blueprint(&id, &chunks)?,
            });
        }
        let footer = proto::RrdFooter { manifests };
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

fn encode_blueprint(id: &StoreId, chunks: &[(ChunkBatch, Placement)]) -> anyhow::Result<proto::RrdManifest> {
    let mut builder = RrdManifestBuilder::default();
    for (chunk, placement) in chunks {
        builder.append(chunk, placement.span, placement.uncompressed_bytes)?;
    }
    Ok(builder.build(id.clone())?.to_transport(())?)
}
