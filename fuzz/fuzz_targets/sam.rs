//! The `.sam` reader on arbitrary bytes: it may reject them, never panic; what it accepts writes
//! back to the same table and builds an activation matrix that senses finite values.
#![no_main]

use libfuzzer_sys::fuzz_target;
use neurogen::sensors::{ActivationMatrix, SamTable};
use neurogen::spec::{AngleIndex, DistanceLookup, NUM_SENSORS};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(table) = SamTable::parse(text, "fuzz.sam") else { return };
    assert_eq!(table.raw.len(), table.nsensors * table.nangles * table.ndistances);
    let again = SamTable::parse(&table.to_sam_string(), "again.sam").expect("a written table reads back");
    assert_eq!(again.raw, table.raw);
    for order in [AngleIndex::Clockwise, AngleIndex::CounterClockwise] {
        for lookup in [DistanceLookup::Nearest, DistanceLookup::Linear] {
            let Ok(m) = ActivationMatrix::from_sam(&table, order, lookup, "fuzz.sam") else { continue };
            let mut acc = [0.0f32; NUM_SENSORS];
            for gap_mm in [-5.0, 0.0, 0.4, 7.3, 1e6, f32::NAN] {
                for angle_rad in [-7.0, -3.1, 0.0, 1.0, 3.2, 40.0] {
                    m.accumulate(gap_mm, angle_rad, &mut acc);
                }
            }
            assert!(acc.iter().all(|v| v.is_finite()));
        }
    }
});
