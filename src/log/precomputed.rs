//! The default blueprints as data (`assets/blueprints/`): each a Rerun blueprint file (`.rbl`)
//! written by this program from the blueprint code, with the description of the blueprint it was
//! written from. A file-only recording whose blueprint is one of these gets the file's messages
//! and chunk manifest copied in, instead of building, encoding and indexing its few dozen chunks
//! while the run starts (`docs/performance.md`, "Recording, round 9"). Any other blueprint (more
//! replays, a viewer watching) is built as before.

use anyhow::Context as _;
use re_protos::external::prost::Message as _;
use re_protos::log_msg::v1alpha1 as proto;
use rerun::blueprint::Blueprint;
use rerun::external::re_log_encoding::{Decodable as _, MessageHeader, StreamFooter};

use super::deferred::RrdFile;

/// Each asset: the description of the blueprint it holds (see [`describe`]), and the file.
const ASSETS: [(&str, &[u8]); 2] = [
    (
        include_str!("../../assets/blueprints/evolution.txt"),
        include_bytes!("../../assets/blueprints/evolution.rbl"),
    ),
    (
        include_str!("../../assets/blueprints/evolution-modular.txt"),
        include_bytes!("../../assets/blueprints/evolution-modular.rbl"),
    ),
];

/// A blueprint as its file has it, ready to be copied into a recording.
pub struct PrecomputedBlueprint {
    /// The blueprint's messages, as framed in the file after its stream header: they go right
    /// after the recording's own stream header (the same 12 bytes), where the manifest's byte
    /// offsets point.
    pub messages: &'static [u8],
    /// The blueprint store's chunk manifest, for the recording's footer.
    pub manifest: proto::RrdManifest,
}

/// The blueprint's description: its `Debug` form without the random ids of its views and
/// containers, which is all that tells two blueprints apart.
pub fn describe(blueprint: &Blueprint) -> String {
    let text = format!("{blueprint:?}");
    let mut out = String::with_capacity(text.len());
    let mut rest = text.as_str();
    while let Some((before, after)) = split_at_uuid(rest) {
        out.push_str(before);
        out.push_str("<id>");
        rest = after;
    }
    out.push_str(rest);
    out
}

/// The text before the first UUID (8-4-4-4-12 hex digits) and the text after it.
fn split_at_uuid(text: &str) -> Option<(&str, &str)> {
    const GROUPS: [usize; 5] = [8, 4, 4, 4, 12];
    const LEN: usize = 36;
    let bytes = text.as_bytes();
    let is_uuid = |at: usize| {
        let mut i = at;
        GROUPS.iter().enumerate().all(|(g, &n)| {
            let hex = bytes[i..i + n].iter().all(u8::is_ascii_hexdigit);
            i += n;
            let dash = g == GROUPS.len() - 1 || bytes[i] == b'-';
            i += 1;
            hex && dash
        })
    };
    (0..bytes.len().saturating_sub(LEN - 1))
        .find(|&at| is_uuid(at))
        .map(|at| (&text[..at], &text[at + LEN..]))
}

/// The asset that holds `blueprint`, if one does and this build can copy it.
pub fn lookup(blueprint: &Blueprint) -> Option<PrecomputedBlueprint> {
    let description = describe(blueprint);
    let (_, file) = ASSETS.iter().find(|(text, _)| text.trim_end() == description)?;
    parse(file).ok()
}

/// The messages and the manifest of a blueprint file as the tests write it (`write_file`), checked
/// against this build's stream header.
fn parse(file: &'static [u8]) -> anyhow::Result<PrecomputedBlueprint> {
    let header = RrdFile::stream_header()?;
    anyhow::ensure!(
        file.len() > header.len() + StreamFooter::ENCODED_SIZE_BYTES && file.starts_with(&header),
        "not a blueprint file of this build's Rerun"
    );
    let end = StreamFooter::from_rrd_bytes(&file[file.len() - StreamFooter::ENCODED_SIZE_BYTES..])?;
    let entry = end.entries.first().context("a blueprint file without a footer")?;
    let span = entry.rrd_footer_byte_span_from_start_excluding_header;
    let (start, len) = (usize::try_from(span.start)?, usize::try_from(span.len)?);
    let messages_end =
        start.checked_sub(MessageHeader::ENCODED_SIZE_BYTES).context("a footer out of place")?;
    anyhow::ensure!(messages_end >= header.len() && start + len <= file.len(), "a footer out of place");
    let footer = proto::RrdFooter::decode(&file[start..start + len])?;
    let [manifest] = <[proto::RrdManifest; 1]>::try_from(footer.manifests)
        .map_err(|m| anyhow::anyhow!("{} manifests in a blueprint file, not 1", m.len()))?;
    Ok(PrecomputedBlueprint { messages: &file[header.len()..messages_end], manifest })
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use rerun::log::LogMsg;
    use rerun::sink::LogSink as _;

    use super::*;

    /// What the assets are written from, by file name (the blueprint code, `blueprint.rs`).
    fn sources() -> [(&'static str, Blueprint); 2] {
        [
            ("evolution", crate::log::evolution_blueprint(&[], false)),
            ("evolution-modular", crate::log::evolution_blueprint(&[], true)),
        ]
    }

    /// Writes `blueprint` as a Rerun blueprint file at `path`: its store's messages alone, as a
    /// recording with this blueprint would have them.
    fn write_file(blueprint: Blueprint, path: &Path) -> anyhow::Result<()> {
        let (rec, storage) = rerun::RecordingStreamBuilder::new(crate::log::logger::APPLICATION_ID)
            .with_blueprint(blueprint)
            .memory()?;
        rec.flush_blocking()?;
        let messages: Vec<LogMsg> = storage
            .take()
            .into_iter()
            .filter(|msg| match msg {
                LogMsg::SetStoreInfo(info) => info.info.store_id.is_blueprint(),
                LogMsg::ArrowMsg(store, _) => store.is_blueprint(),
                LogMsg::BlueprintActivationCommand(_) => true,
            })
            .collect();
        drop(rec);
        let (sink, handle) = RrdFile::split(None)?;
        handle.open(path)?;
        for msg in messages {
            sink.send(msg);
        }
        drop(sink);
        match handle.error() {
            Some(e) => anyhow::bail!("cannot write {}: {e}", path.display()),
            None => Ok(()),
        }
    }

    const ASSET_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/blueprints");

    /// The assets are the blueprints the code builds; `NEUROGEN_BLESS=1` writes them again.
    #[test]
    fn the_blueprint_assets_are_what_the_code_builds() {
        let bless = std::env::var_os("NEUROGEN_BLESS").is_some();
        for ((name, blueprint), (text, _)) in sources().into_iter().zip(ASSETS) {
            let description = describe(&blueprint);
            if bless {
                let dir = Path::new(ASSET_DIR);
                std::fs::write(dir.join(format!("{name}.txt")), format!("{description}\n")).unwrap();
                write_file(blueprint, &dir.join(format!("{name}.rbl"))).unwrap();
            } else {
                assert_eq!(
                    text.trim_end(),
                    description,
                    "assets/blueprints/{name}.txt is not the blueprint the code builds: run \
                     `NEUROGEN_BLESS=1 cargo test --release --lib blueprint_assets` and commit the files"
                );
            }
        }
    }

    /// Each asset is found for its blueprint and can be copied into this build's recordings; other
    /// blueprints are not matched.
    #[test]
    fn each_default_blueprint_is_found_and_others_are_not() {
        for (name, blueprint) in sources() {
            let found = lookup(&blueprint).unwrap_or_else(|| panic!("no usable asset for {name}"));
            assert!(found.messages.len() > 1000, "{name}");
            assert!(found.manifest.store_id.is_some(), "{name}");
        }
        let extra = [("every_10".to_string(), "best of generation 10".to_string())];
        assert!(lookup(&crate::log::evolution_blueprint(&extra, false)).is_none());
        assert!(lookup(&crate::log::replay_blueprint("replay", "a replay", false)).is_none());
    }

    /// A recording that starts with a precomputed blueprint decodes, and its footer's manifests,
    /// the blueprint's copied in, point at the chunks they index.
    #[test]
    fn a_recording_with_a_precomputed_blueprint_has_a_footer_that_points_at_its_chunks() {
        use rerun::external::re_log_encoding::RawRrdManifest;

        let blueprint = lookup(&crate::log::evolution_blueprint(&[], false)).unwrap();
        let path = std::env::temp_dir().join(format!("neurogen-precomputed-{}.rrd", std::process::id()));
        let (sink, handle) = RrdFile::split(Some(blueprint)).unwrap();
        handle.open(&path).unwrap();
        let (rec, storage) =
            rerun::RecordingStreamBuilder::new(crate::log::logger::APPLICATION_ID).memory().unwrap();
        rec.log_static("world", &rerun::Points2D::new([[1.0, 2.0]])).unwrap();
        rec.set_time_sequence("step", 3);
        rec.log("robot", &rerun::Points2D::new([[3.0, 4.0]])).unwrap();
        rec.flush_blocking().unwrap();
        for msg in storage.take() {
            sink.send(msg);
        }
        drop(sink);
        assert_eq!(handle.error(), None);
        let bytes = std::fs::read(&path).unwrap();
        let _ = std::fs::remove_file(&path);

        let mut decoded = Vec::new();
        for msg in rerun::external::re_log_encoding::DecoderApp::decode_eager(bytes.as_slice()).unwrap() {
            if let LogMsg::ArrowMsg(store, arrow) = msg.unwrap() {
                decoded.push((store.is_blueprint(), arrow.chunk_id));
            }
        }
        let manifests = RawRrdManifest::from_rrd_bytes(&bytes).unwrap();
        assert_eq!(manifests.len(), 2, "a manifest for the recording and one for the blueprint");
        let mut indexed = Vec::new();
        for manifest in &manifests {
            let rows = manifest
                .col_chunk_id()
                .unwrap()
                .zip(manifest.col_chunk_byte_offset().unwrap())
                .zip(manifest.col_chunk_byte_size().unwrap());
            for ((id, offset), size) in rows {
                let body = &bytes[offset as usize..(offset + size) as usize];
                let msg = proto::ArrowMsg::decode(body).unwrap();
                assert_eq!(msg.chunk_id, Some((*id).into()), "the chunk at {offset}");
                indexed.push((manifest.store_id.is_blueprint(), *id));
            }
        }
        decoded.sort();
        indexed.sort();
        assert_eq!(indexed, decoded);
        assert!(decoded.iter().filter(|(blueprint, _)| *blueprint).count() > 20);
        assert!(decoded.iter().filter(|(blueprint, _)| !*blueprint).count() >= 2);
    }

    #[test]
    fn descriptions_have_no_ids() {
        let a = describe(&crate::log::evolution_blueprint(&[], false));
        let b = describe(&crate::log::evolution_blueprint(&[], false));
        assert_eq!(a, b);
        assert!(a.contains("id: <id>"), "{a}");
        assert_ne!(a, describe(&crate::log::evolution_blueprint(&[], true)));
        assert_eq!(split_at_uuid("x 0123abcd-0000-1111-2222-333344445555 y"), Some(("x ", " y")));
        assert_eq!(split_at_uuid("x 0123abcd-0000-1111-2222-33334444555 y"), None);
    }
}
