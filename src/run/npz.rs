//! numpy's `.npz`: a zip of `.npy` arrays (format 1.0), stored uncompressed, what `numpy.load`
//! reads into a dict of arrays.

use std::fmt::Write as _;

/// An array's element type, as numpy names it.
enum Dtype {
    F64,
    F32,
    I64,
    /// Unicode strings of at most this many characters (UTF-32, little-endian).
    Str(usize),
}

impl Dtype {
    fn descr(&self) -> String {
        match self {
            Dtype::F64 => "<f8".into(),
            Dtype::F32 => "<f4".into(),
            Dtype::I64 => "<i8".into(),
            Dtype::Str(n) => format!("<U{n}"),
        }
    }
}

/// An `.npz` being put together in memory.
#[derive(Default)]
pub struct Npz {
    entries: Vec<(String, Vec<u8>)>,
}

impl Npz {
    /// Adds `name` of `shape` (row-major) with f64 `data`.
    pub fn f64(&mut self, name: &str, shape: &[usize], data: &[f64]) {
        let bytes = data.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.push(name, Dtype::F64, shape, bytes);
    }

    /// Adds `name` of `shape` with f32 `data`.
    pub fn f32(&mut self, name: &str, shape: &[usize], data: &[f32]) {
        let bytes = data.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.push(name, Dtype::F32, shape, bytes);
    }

    /// Adds `name` of `shape` with i64 `data`.
    pub fn i64(&mut self, name: &str, shape: &[usize], data: &[i64]) {
        let bytes = data.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.push(name, Dtype::I64, shape, bytes);
    }

    /// Adds `name`, a one-dimensional array of strings.
    pub fn strings(&mut self, name: &str, data: &[&str]) {
        let width = data.iter().map(|s| s.chars().count()).max().unwrap_or(0).max(1);
        let mut bytes = Vec::with_capacity(data.len() * width * 4);
        for s in data {
            let chars: Vec<u32> = s.chars().map(u32::from).collect();
            for i in 0..width {
                bytes.extend_from_slice(&chars.get(i).copied().unwrap_or(0).to_le_bytes());
            }
        }
        self.push(name, Dtype::Str(width), &[data.len()], bytes);
    }

    fn push(&mut self, name: &str, dtype: Dtype, shape: &[usize], data: Vec<u8>) {
        let mut dims = String::new();
        for d in shape {
            let _ = write!(dims, "{d}, ");
        }
        let dims = if shape.len() == 1 {
            dims.trim_end().to_string()
        } else {
            dims.trim_end_matches(", ").to_string()
        };
        let mut header =
            format!("{{'descr': '{}', 'fortran_order': False, 'shape': ({dims}), }}", dtype.descr());
        // The magic, version and length take 10 bytes; the header ends in a newline at a multiple of 64.
        while (10 + header.len() + 1) % 64 != 0 {
            header.push(' ');
        }
        header.push('\n');
        let mut npy = b"\x93NUMPY\x01\x00".to_vec();
        npy.extend_from_slice(&(header.len() as u16).to_le_bytes());
        npy.extend_from_slice(header.as_bytes());
        npy.extend_from_slice(&data);
        self.entries.push((format!("{name}.npy"), npy));
    }

    /// The zip file: each array stored as it is, then the central directory.
    pub fn finish(self) -> Vec<u8> {
        let (mut out, mut central) = (Vec::new(), Vec::new());
        let count = self.entries.len() as u16;
        for (name, data) in &self.entries {
            let offset = out.len() as u32;
            let mut crc = flate2::Crc::new();
            crc.update(data);
            // Version 2.0, no flags, stored, 1980-01-01 00:00, then the checksum and sizes.
            let fields = |sig: u32| {
                let mut h = sig.to_le_bytes().to_vec();
                for v in [20u16, 0, 0, 0, 0x21] {
                    h.extend_from_slice(&v.to_le_bytes());
                }
                for v in [crc.sum(), data.len() as u32, data.len() as u32] {
                    h.extend_from_slice(&v.to_le_bytes());
                }
                h
            };
            out.extend(fields(0x0403_4b50));
            out.extend_from_slice(&(name.len() as u16).to_le_bytes());
            out.extend_from_slice(&0u16.to_le_bytes());
            out.extend_from_slice(name.as_bytes());
            out.extend_from_slice(data);
            central.extend_from_slice(&0x0201_4b50u32.to_le_bytes());
            central.extend_from_slice(&20u16.to_le_bytes());
            central.extend(fields(0).split_off(4));
            for v in [name.len() as u16, 0, 0, 0, 0] {
                central.extend_from_slice(&v.to_le_bytes());
            }
            central.extend_from_slice(&0u32.to_le_bytes());
            central.extend_from_slice(&offset.to_le_bytes());
            central.extend_from_slice(name.as_bytes());
        }
        let (central_at, central_len) = (out.len() as u32, central.len() as u32);
        out.extend(central);
        out.extend_from_slice(&0x0605_4b50u32.to_le_bytes());
        for v in [0u16, 0, count, count] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(&central_len.to_le_bytes());
        out.extend_from_slice(&central_at.to_le_bytes());
        out.extend_from_slice(&0u16.to_le_bytes());
        out
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The entries of a zip written by [`Npz::finish`], read from its central directory:
    /// name and stored bytes, checked against their checksums.
    pub(crate) fn entries(zip: &[u8]) -> Vec<(String, Vec<u8>)> {
        let u16_at = |i: usize| u16::from_le_bytes([zip[i], zip[i + 1]]) as usize;
        let u32_at = |i: usize| u32::from_le_bytes([zip[i], zip[i + 1], zip[i + 2], zip[i + 3]]) as usize;
        let end = zip.len() - 22;
        assert_eq!(u32_at(end), 0x0605_4b50, "the end of central directory");
        let (count, mut at) = (u16_at(end + 10), u32_at(end + 16));
        let mut out = Vec::new();
        for _ in 0..count {
            assert_eq!(u32_at(at), 0x0201_4b50);
            let (crc, size, name_len, local) =
                (u32_at(at + 16), u32_at(at + 20), u16_at(at + 28), u32_at(at + 42));
            let name = String::from_utf8(zip[at + 46..at + 46 + name_len].to_vec()).unwrap();
            let data_at = local + 30 + u16_at(local + 26) + u16_at(local + 28);
            let data = zip[data_at..data_at + size].to_vec();
            let mut c = flate2::Crc::new();
            c.update(&data);
            assert_eq!(c.sum() as usize, crc, "{name}'s checksum");
            out.push((name, data));
            at += 46 + name_len;
        }
        out
    }

    /// An `.npy`'s header dict and data.
    pub(crate) fn npy(bytes: &[u8]) -> (String, &[u8]) {
        assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
        let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + len) % 64, 0, "the data starts aligned");
        (String::from_utf8(bytes[10..10 + len].to_vec()).unwrap(), &bytes[10 + len..])
    }

    #[test]
    fn arrays_are_stored_with_numpys_headers() {
        let mut z = Npz::default();
        z.f64("fitness", &[3], &[0.5, f64::NEG_INFINITY, 1.0]);
        z.f32("genomes", &[2, 2], &[1.0, 2.0, 3.0, 4.0]);
        z.strings("names", &["final_x", "speed"]);
        let entries = entries(&z.finish());
        let names: Vec<&str> = entries.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["fitness.npy", "genomes.npy", "names.npy"]);
        let (header, data) = npy(&entries[0].1);
        assert!(header.starts_with("{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }"), "{header}");
        assert_eq!(f64::from_le_bytes(data[8..16].try_into().unwrap()), f64::NEG_INFINITY);
        let (header, data) = npy(&entries[1].1);
        assert!(header.contains("'descr': '<f4'") && header.contains("'shape': (2, 2)"), "{header}");
        assert_eq!(data.len(), 16);
        let (header, data) = npy(&entries[2].1);
        assert!(header.contains("'descr': '<U7'") && header.contains("'shape': (2,)"), "{header}");
        assert_eq!(data.len(), 2 * 7 * 4);
        assert_eq!(u32::from_le_bytes(data[28..32].try_into().unwrap()), u32::from('s'));
    }
}
