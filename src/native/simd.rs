//! Fixed-width blocks for the native kernels' own loops: `[f32; L]` arrays whose element-wise
//! operations the compiler turns into one AVX-512 (or two AVX2, or four NEON) instructions inside
//! the `multiversion` functions that use them.

/// Lanes of a block: one 512-bit register of f32.
pub const L: usize = 16;

/// Which code the hand-vectorized kernels (attention, layer norm) run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// The widest this processor has: AVX-512, else AVX2 with FMA, else portable (x86-64); NEON,
    /// else portable (aarch64).
    Best,
    /// AVX2 with FMA if present, else portable (tests run it on AVX-512 machines too; on
    /// aarch64 it is portable, so the tests' three choices cover both paths there as well).
    Avx2,
    /// Plain Rust that the compiler vectorizes as it can.
    Portable,
}

/// What [`Isa`] resolves to on this processor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resolved {
    Avx512,
    Avx2,
    /// aarch64's Advanced SIMD: four 128-bit registers per 16-lane block, fused multiply-add.
    Neon,
    Portable,
}

impl Isa {
    /// The instruction set this choice runs here (detected at run time).
    pub fn resolve(self) -> Resolved {
        #[cfg(target_arch = "x86_64")]
        {
            let avx512 = is_x86_feature_detected!("avx512f");
            let avx2 = is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma");
            match self {
                Isa::Best if avx512 => return Resolved::Avx512,
                Isa::Best | Isa::Avx2 if avx2 => return Resolved::Avx2,
                _ => {}
            }
        }
        // NEON is in the aarch64 baseline, but it is detected as the x86 extensions are, so that
        // a build for a target without it (or a kernel that masks it) falls back instead of
        // faulting.
        #[cfg(target_arch = "aarch64")]
        if self == Isa::Best && std::arch::is_aarch64_feature_detected!("neon") {
            return Resolved::Neon;
        }
        Resolved::Portable
    }
}

/// ln 2 in two parts, so that `x − n·ln 2` loses nothing (Cephes).
pub const LN2_HI: f32 = 0.693_359_4;
pub const LN2_LO: f32 = -2.121_944_4e-4;
/// The polynomial of `e^r` on |r| ≤ ln 2 / 2, highest degree first (Cephes' `expf`):
/// `e^r ≈ (((((p0 r + p1) r + p2) r + p3) r + p4) r + p5) r² + r + 1`.
pub const EXP_POLY: [f32; 6] = [
    1.987_569_1e-4,
    1.398_199_9e-3,
    8.333_452e-3,
    4.166_579_6e-2,
    1.666_666_5e-1,
    0.5,
];
/// Below this, `e^x` is taken as 0 (it is under f32's smallest normal).
pub const EXP_MIN: f32 = -87.3;

/// `e^x` lane by lane (Cephes' `expf`: range reduction by ln 2, degree-6 polynomial; relative
/// error below 2e-7 on the range softmax uses, x ≤ 0). `-inf` and anything below −87.3 give 0.
#[inline(always)]
pub fn exp16(x: [f32; L]) -> [f32; L] {
    let mut out = [0.0f32; L];
    for l in 0..L {
        let xl = x[l].clamp(EXP_MIN, 88.7);
        let n = (xl * std::f32::consts::LOG2_E + 0.5).floor();
        let r = xl - n * LN2_HI - n * LN2_LO;
        let mut p = EXP_POLY[0];
        for &c in &EXP_POLY[1..] {
            p = p * r + c;
        }
        let y = p * r * r + r + 1.0;
        let scale = f32::from_bits(((n as i32 + 127) << 23) as u32);
        out[l] = if x[l] < EXP_MIN { 0.0 } else { y * scale };
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp16_matches_libm_on_the_softmax_range() {
        let mut worst = 0.0f64;
        for k in 0..10_000 {
            let x0 = -87.0 + 87.0 * k as f32 / 10_000.0;
            let x: [f32; L] = std::array::from_fn(|l| x0 + l as f32 * 1e-3);
            let y = exp16(x);
            for l in 0..L {
                let want = (x[l] as f64).exp();
                worst = worst.max(((y[l] as f64 - want) / want).abs());
            }
        }
        assert!(worst < 5e-7, "worst relative error {worst}");
        let y = exp16([f32::NEG_INFINITY; L]);
        assert!(y.iter().all(|&v| v == 0.0));
        assert_eq!(exp16([0.0; L])[0], 1.0);
    }
}
