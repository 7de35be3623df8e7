//! Whether a file is a whole `.rrd` recording, read from its two ends: Rerun's stream header
//! (`RRF2`) at the start, and at the end the stream footer that Rerun's file sink writes last
//! (`RRF2` `FOOT`, one entry), pointing at an RRD footer that ends where the stream footer begins.
//! A recording cut short (a run killed, a full disk) or a file that is not one fails.

use std::io::{Read as _, Seek as _, SeekFrom};
use std::path::Path;

/// The stream footer's size with its one entry: the footer's span (start, length: u64 each),
/// its checksum (u32), then `RRF2`, `FOOT` and the entry count (u32).
const STREAM_FOOTER_BYTES: u64 = 32;
const FOURCC: &[u8; 4] = b"RRF2";

/// Why a file is not a whole recording, in words for a message.
pub fn check_whole_recording(path: &Path) -> Result<(), String> {
    let mut file = std::fs::File::open(path).map_err(|e| format!("cannot be read ({e})"))?;
    check_whole_recording_file(&mut file)
}

/// [`check_whole_recording`] of a file already open (read from its start; left anywhere).
pub fn check_whole_recording_file(file: &mut std::fs::File) -> Result<(), String> {
    file.seek(SeekFrom::Start(0)).map_err(|e| format!("cannot be read ({e})"))?;
    let len = file.metadata().map_err(|e| format!("cannot be read ({e})"))?.len();
    let mut head = [0u8; 4];
    if len < 4 + STREAM_FOOTER_BYTES || file.read_exact(&mut head).is_err() || &head != FOURCC {
        return Err("is not a Rerun recording (no `RRF2` header)".into());
    }
    let mut tail = [0u8; STREAM_FOOTER_BYTES as usize];
    file.seek(SeekFrom::End(-(STREAM_FOOTER_BYTES as i64)))
        .and_then(|_| file.read_exact(&mut tail))
        .map_err(|e| format!("cannot be read ({e})"))?;
    let u64_at = |i: usize| u64::from_le_bytes(tail[i..i + 8].try_into().unwrap_or_default());
    let (start, footer_len) = (u64_at(0), u64_at(8));
    let entries = u32::from_le_bytes(tail[28..32].try_into().unwrap_or_default());
    let ends_right = start.checked_add(footer_len) == Some(len - STREAM_FOOTER_BYTES);
    if &tail[20..24] != FOURCC || &tail[24..28] != b"FOOT" || entries != 1 || !ends_right {
        return Err("is not whole: it has no footer (a run stopped before its end, or a full disk)".into());
    }
    Ok(())
}
