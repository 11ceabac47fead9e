//! The three arithmetics of the interpreter and the one rounding function.
//!
//! # The rounding rule
//!
//! Every value is stored as an `f64`. Under a precision `p`:
//!
//! 1. **Inputs are rounded when they enter**: literals, parameters, uniforms,
//!    texels and `xyz_screen` are passed through [`round`] once.
//! 2. **Every operation rounds its result**: each operator and each built-in
//!    first rounds its operands (a no-op for values that came out of another
//!    operation, since rounding is idempotent) and then computes its result in
//!    `f64` from those operands and rounds **each result component once**.
//!
//! For `+ - * /` and `sqrt` this is exactly IEEE arithmetic in `p`: `f64` has
//! more than `2q + 2` significand bits for `q` = 24 (f32) and 11 (f16), so
//! computing in `f64` and rounding again gives the correctly rounded result
//! (double rounding is innocuous). Composite built-ins (`dot`, `length`,
//! `normalize`, `lerp`, `m * v`, `invert`, …) are evaluated in `f64` and
//! rounded once per result component: they model a correctly rounded unit of
//! that precision, not the intermediate roundings of a particular GPU. The
//! gap between the two is what comparison tolerances are for.
//!
//! Rounding is round-to-nearest, ties-to-even, with gradual underflow
//! (subnormals) and overflow to ±∞. NaN stays NaN; the sign of zero is kept.

/// The arithmetic used for every operation.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Default)]
pub enum Precision {
    /// IEEE binary64: the reference semantics. [`round`] is the identity.
    #[default]
    F64,
    /// IEEE binary32 (`x as f32 as f64`).
    F32,
    /// IEEE binary16 (half): 11-bit significand, largest finite 65504,
    /// smallest subnormal 2^-24.
    F16,
}

impl Precision {
    pub const ALL: [Precision; 3] = [Precision::F64, Precision::F32, Precision::F16];

    pub fn name(self) -> &'static str {
        match self {
            Precision::F64 => "f64",
            Precision::F32 => "f32",
            Precision::F16 => "f16",
        }
    }

    /// `x` rounded to this precision; see [`round`].
    pub fn round(self, x: f64) -> f64 {
        round(self, x)
    }
}

impl std::fmt::Display for Precision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// `x` rounded to the nearest value of precision `p` (ties to even), with
/// subnormals, overflow to ±∞, NaN kept and the sign of zero kept.
pub fn round(p: Precision, x: f64) -> f64 {
    match p {
        Precision::F64 => x,
        Precision::F32 => x as f32 as f64,
        Precision::F16 => round_f16(x),
    }
}

/// Largest finite binary16 value.
pub const F16_MAX: f64 = 65504.0;
/// Smallest positive normal binary16 value, 2^-14.
pub const F16_MIN_NORMAL: f64 = 1.0 / 16384.0;
/// Smallest positive subnormal binary16 value, 2^-24.
pub const F16_MIN_SUBNORMAL: f64 = 1.0 / 16777216.0;

/// 2^e as an `f64`, exact for -1022 <= e <= 1023.
fn pow2(e: i32) -> f64 {
    f64::from_bits(((e + 1023) as u64) << 52)
}

/// Round to IEEE binary16, returned as the (exactly representable) `f64`.
///
/// The quantum (the spacing of binary16 values around `|x|`) is
/// 2^(e - 10) where e is the binary exponent of `|x|`, but never below
/// 2^-24 (the subnormal spacing). `|x| / quantum` is exact (a power-of-two
/// scaling), rounding it to an integer with ties-to-even and scaling back
/// gives the nearest binary16 value; anything above 65504 after rounding
/// (that is, |x| >= 65520) overflows to ±∞.
fn round_f16(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    let a = x.abs();
    // Unbiased exponent of `a`; f64 subnormals give -1023, clamped below.
    let e = ((a.to_bits() >> 52) & 0x7ff) as i32 - 1023;
    let e = e.clamp(-14, 1023);
    let quantum = pow2(e - 10);
    let r = (a / quantum).round_ties_even() * quantum;
    let r = if r > F16_MAX { f64::INFINITY } else { r };
    r.copysign(x)
}

/// Decodes an IEEE binary16 bit pattern (test oracle and utility).
pub fn f16_from_bits(bits: u16) -> f64 {
    let sign = if bits & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exp = ((bits >> 10) & 0x1f) as i32;
    let frac = (bits & 0x3ff) as f64;
    let mag = match exp {
        0 => frac * F16_MIN_SUBNORMAL,
        31 if frac == 0.0 => f64::INFINITY,
        31 => f64::NAN,
        _ => (1.0 + frac / 1024.0) * pow2(exp - 15),
    };
    sign * mag
}

#[cfg(test)]
#[allow(clippy::excessive_precision)] // exact decimal expansions of f32/f16 values
mod tests {
    use super::*;

    fn same(a: f64, b: f64) -> bool {
        (a.is_nan() && b.is_nan()) || (a == b && a.is_sign_negative() == b.is_sign_negative())
    }

    #[test]
    fn f64_is_identity() {
        for x in [0.1, -0.0, 1e300, 5e-324, f64::INFINITY, f64::NAN, 1.0 / 3.0] {
            assert!(same(round(Precision::F64, x), x));
        }
    }

    #[test]
    fn f32_rounding() {
        assert_eq!(round(Precision::F32, 0.1), 0.100000001490116119384765625);
        assert_eq!(round(Precision::F32, 1.0 / 3.0), 0.3333333432674407958984375);
        assert_eq!(round(Precision::F32, 1e39), f64::INFINITY);
        assert_eq!(round(Precision::F32, -1e39), f64::NEG_INFINITY);
        assert_eq!(round(Precision::F32, f32::MAX as f64), f32::MAX as f64);
        // Subnormal f32 and underflow to signed zero.
        assert_eq!(round(Precision::F32, 1.5e-45), 1.401298464324817e-45);
        assert!(same(round(Precision::F32, -1e-50), -0.0));
        // Ties to even: 1 + 2^-24 is halfway between 1 and 1 + 2^-23.
        assert_eq!(round(Precision::F32, 1.0 + pow2(-24)), 1.0);
        assert_eq!(round(Precision::F32, 1.0 + 3.0 * pow2(-24)), 1.0 + 4.0 * pow2(-24));
        assert!(round(Precision::F32, f64::NAN).is_nan());
    }

    #[test]
    fn f16_ordinary_values() {
        let p = Precision::F16;
        assert_eq!(p.round(1.0 / 3.0), 0.333251953125);
        assert_eq!(p.round(0.1), 0.0999755859375);
        assert_eq!(p.round(2.0f64.sqrt()), 1.4140625);
        assert_eq!(p.round(std::f64::consts::PI), 3.140625);
        assert_eq!(p.round(1000.3), 1000.5);
        assert_eq!(p.round(2049.0), 2048.0); // tie: 2048 is even
        assert_eq!(p.round(2051.0), 2052.0); // tie: 2052 is even
        assert_eq!(p.round(-1.0 / 3.0), -0.333251953125);
    }

    #[test]
    fn f16_overflow_and_max() {
        let p = Precision::F16;
        assert_eq!(p.round(65504.0), 65504.0);
        assert_eq!(p.round(65519.99), 65504.0);
        assert_eq!(p.round(65520.0), f64::INFINITY); // tie rounds to the even "65536" = overflow
        assert_eq!(p.round(1e10), f64::INFINITY);
        assert_eq!(p.round(-70000.0), f64::NEG_INFINITY);
        assert_eq!(p.round(f64::MAX), f64::INFINITY);
        assert_eq!(p.round(f64::NEG_INFINITY), f64::NEG_INFINITY);
        assert!(p.round(f64::NAN).is_nan());
    }

    #[test]
    fn f16_subnormals_and_underflow() {
        let p = Precision::F16;
        assert_eq!(p.round(F16_MIN_NORMAL), F16_MIN_NORMAL);
        assert_eq!(p.round(F16_MIN_SUBNORMAL), F16_MIN_SUBNORMAL);
        assert_eq!(p.round(3.0 * F16_MIN_SUBNORMAL), 3.0 * F16_MIN_SUBNORMAL);
        // 1e-5 is 167.77 subnormal quanta.
        assert_eq!(p.round(1e-5), 168.0 * F16_MIN_SUBNORMAL);
        // Half the smallest subnormal ties to even zero; a bit more rounds up.
        assert!(same(p.round(0.5 * F16_MIN_SUBNORMAL), 0.0));
        assert_eq!(p.round(0.51 * F16_MIN_SUBNORMAL), F16_MIN_SUBNORMAL);
        assert_eq!(p.round(1.5 * F16_MIN_SUBNORMAL), 2.0 * F16_MIN_SUBNORMAL);
        assert!(same(p.round(-1e-10), -0.0));
        assert!(same(p.round(-0.0), -0.0));
        assert!(same(p.round(5e-324), 0.0));
    }

    /// Every finite binary16 value is a fixed point; every midpoint between
    /// neighbours rounds to the one with an even significand, and points
    /// just off the midpoint round to the nearer neighbour.
    #[test]
    fn f16_exhaustive() {
        for bits in 0u16..0x7c00 {
            let v = f16_from_bits(bits);
            assert!(same(round(Precision::F16, v), v), "{bits:#x}");
            assert!(same(round(Precision::F16, -v), -v), "{bits:#x}");
            let next = f16_from_bits(bits + 1); // 0x7bff + 1 is +inf
            let next_finite = if next.is_infinite() { 65536.0 } else { next };
            let mid = (v + next_finite) / 2.0;
            let even = if bits % 2 == 0 { v } else { next };
            assert!(same(round(Precision::F16, mid), even), "mid of {bits:#x}");
            let below = mid - (next_finite - v) / 1024.0;
            let above = mid + (next_finite - v) / 1024.0;
            assert!(same(round(Precision::F16, below), v), "below mid of {bits:#x}");
            assert!(same(round(Precision::F16, above), next), "above mid of {bits:#x}");
        }
    }

    #[test]
    fn decoder() {
        assert_eq!(f16_from_bits(0x3c00), 1.0);
        assert_eq!(f16_from_bits(0x7bff), 65504.0);
        assert_eq!(f16_from_bits(0x0001), F16_MIN_SUBNORMAL);
        assert_eq!(f16_from_bits(0x0400), F16_MIN_NORMAL);
        assert_eq!(f16_from_bits(0x7c00), f64::INFINITY);
        assert_eq!(f16_from_bits(0xfc00), f64::NEG_INFINITY);
        assert!(f16_from_bits(0x7e00).is_nan());
        assert!(same(f16_from_bits(0x8000), -0.0));
        assert_eq!(f16_from_bits(0x3555), 0.333251953125);
    }

    #[test]
    fn rounding_is_idempotent() {
        for p in Precision::ALL {
            for x in [0.1, 1.0 / 3.0, 12345.678, 1e-7, -2.5e-6, 7e4, 1e-30] {
                let r = p.round(x);
                assert!(same(p.round(r), r), "{p} {x}");
            }
        }
    }
}
