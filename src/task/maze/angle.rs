//! Kheperax's angles: normalised into [-pi, pi) as it does, without its `fmodf` where that
//! provably changes nothing.

/// Kheperax's angle normalisation, `(a + pi).rem_euclid(2 pi) - pi`: into [-pi, pi).
///
/// Without `fmodf` where the result is provably the same: `fmod(x, 2 pi)` is `x` itself for x in
/// [0, 2 pi); for x in [2 pi, 4 pi) it is `x - 2 pi`, which the subtraction gives exactly
/// (Sterbenz: x is within a factor 2 of 2 pi); for x in (-2 pi, 0) `rem_euclid` adds 2 pi to fmod's
/// `x`, as here.
pub fn normalise(a: f32) -> f32 {
    use std::f32::consts::PI;
    const TAU: f32 = 2.0 * PI;
    let x = a + PI;
    let r = if (0.0..TAU).contains(&x) {
        x
    } else if (TAU..2.0 * TAU).contains(&x) {
        x - TAU
    } else if x < 0.0 && x > -TAU {
        x + TAU
    } else {
        x.rem_euclid(TAU)
    };
    r - PI
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalise_is_rem_euclid_everywhere_it_shortcuts() {
        use std::f32::consts::PI;
        let reference = |a: f32| (a + PI).rem_euclid(2.0 * PI) - PI;
        let check = |x: f32| assert_eq!(normalise(x).to_bits(), reference(x).to_bits(), "{x}");
        for i in 0..=2_000_000 {
            check(-20.0 + 40.0 * (i as f32 / 2_000_000.0));
        }
        // Every float near each branch's edges.
        for edge in [0.0f32, PI, -PI, 3.0 * PI, -3.0 * PI, 2.0 * PI, -2.0 * PI] {
            let mut x = f32::from_bits(edge.to_bits().wrapping_sub(3000));
            for _ in 0..6000 {
                check(x);
                x = f32::from_bits(x.to_bits().wrapping_add(1));
            }
        }
        for x in [0.0f32, -0.0, f32::MAX, -f32::MAX, 1e-30, -1e-30] {
            check(x);
        }
    }
}
