//! Deterministic sampling: every random number is a hash of
//! (frame, pixel, sample, dimension), so a frame is the same whatever the
//! thread count, tile order or frame range.
//!
//! 2-D samples are Kensler's correlated multi-jittered pattern ([`Cmj`]) (Pixar
//! technical memo 13-01, 2013): stratified on a near-square grid and in both
//! 1-D projections, for any sample count.

use super::accel::LANES;

/// SplitMix64's finaliser: a fast, well-mixed 64-bit hash.
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
    z ^ (z >> 31)
}

/// The pattern seed of one pixel of one frame for one sampling dimension.
pub fn pattern_seed(frame: u64, pixel: u64, dimension: u64) -> u32 {
    let h = mix64(mix64(mix64(frame ^ 0x9e3779b97f4a7c15) ^ pixel) ^ dimension.wrapping_mul(0xd1b54a32d192ed03));
    (h >> 32) as u32
}

/// The bit mask covering `0..l`.
fn mask_below(l: u32) -> u32 {
    let mut w = l - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w | (w >> 16)
}

/// One round of Kensler's `permute` hash: a bijection of `0..=w`
/// (`w + 1` a power of two) seeded by `p`.
#[inline(always)]
fn permute_round(mut i: u32, w: u32, p: u32) -> u32 {
    i ^= p;
    i = i.wrapping_mul(0xe170893d);
    i ^= p >> 16;
    i ^= (i & w) >> 4;
    i ^= p >> 8;
    i = i.wrapping_mul(0x0929eb3f);
    i ^= p >> 23;
    i ^= (i & w) >> 1;
    i = i.wrapping_mul(1 | p >> 27);
    i = i.wrapping_mul(0x6935fa69);
    i ^= (i & w) >> 11;
    i = i.wrapping_mul(0x74dcb303);
    i ^= (i & w) >> 2;
    i = i.wrapping_mul(0x9e501cc3);
    i ^= (i & w) >> 2;
    i = i.wrapping_mul(0xc860a3df);
    i &= w;
    i ^ (i >> 5)
}

/// Kensler's `permute` for every lane: a hashed permutation of `0..l` with
/// seed `p`. Rounds repeat (cycle-walking) until the value is below `l`,
/// then the result is rotated by `p mod l`. Every input must be below `l`
/// (cycle-walking ends only for those).
#[inline(always)]
fn permute_lanes(i: &mut [u32; LANES], l: u32, p: u32) {
    debug_assert!(i.iter().all(|&x| x < l), "permute input out of range");
    let w = mask_below(l);
    for x in i.iter_mut() {
        *x = permute_round(*x, w, p);
    }
    // Rare: only values that landed in `l..=w` need more rounds.
    for x in i.iter_mut() {
        while *x >= l {
            *x = permute_round(*x, w, p);
        }
    }
    let shift = p % l;
    for x in i.iter_mut() {
        let r = *x + shift;
        *x = if r >= l { r - l } else { r };
    }
}

/// Kensler's `randfloat`: a hashed number in [0, 1).
#[inline(always)]
fn rand_float(mut i: u32, p: u32) -> f32 {
    i ^= p;
    i ^= i >> 17;
    i ^= i >> 10;
    i = i.wrapping_mul(0xb36534e5);
    i ^= i >> 12;
    i ^= i >> 21;
    i = i.wrapping_mul(0x93fc4795);
    i ^= 0xdf6e307f;
    i ^= i >> 17;
    i = i.wrapping_mul(1 | p >> 18);
    // 2^32 + 512 keeps the largest u32 below 1.0 after rounding to f32.
    min_below_one(i as f32 * (1.0 / 4294967808.0))
}

/// Kensler's correlated multi-jittered pattern of `n` samples on an
/// `m × rows` grid (`m = ⌊√n⌋`, `rows = ⌈n/m⌉`), evaluated [`LANES`]
/// samples at a time in lane-parallel integer code (the scalar form cost
/// half of all rendering time).
#[derive(Clone, Copy, Debug)]
pub struct Cmj {
    n: u32,
    m: u32,
    rows: u32,
}

impl Cmj {
    /// The pattern for `n` samples per pixel.
    pub fn new(n: u32) -> Cmj {
        assert!(n > 0, "a pattern has at least one sample");
        let m = ((n as f32).sqrt() as u32).max(1);
        Cmj {
            n,
            m,
            rows: n.div_ceil(m),
        }
    }

    /// How many samples the pattern has.
    pub fn len(&self) -> u32 {
        self.n
    }

    /// Samples `first .. first + LANES` of the pattern with seed `p`, in
    /// `[0, 1)²`; lanes past the last sample repeat it.
    #[inline(always)]
    pub fn samples(&self, first: u32, p: u32) -> [[f32; 2]; LANES] {
        let mut s = [0u32; LANES];
        for (k, x) in s.iter_mut().enumerate() {
            *x = (first + k as u32).min(self.n - 1);
        }
        permute_lanes(&mut s, self.n, p.wrapping_mul(0x51633e2d));
        // s / m and s % m through f32: exact, since s < 2²⁴ (a truncated
        // correctly rounded quotient of such integers is their floor).
        let mut sx = [0u32; LANES];
        let mut sy = [0u32; LANES];
        for k in 0..LANES {
            sy[k] = (s[k] as f32 / self.m as f32) as u32;
            sx[k] = s[k] - sy[k] * self.m;
        }
        permute_lanes(&mut sx, self.m, p.wrapping_mul(0x68bc21eb));
        permute_lanes(&mut sy, self.rows, p.wrapping_mul(0x02e5be93));
        let (m, rows, n) = (self.m as f32, self.rows as f32, self.n as f32);
        let (px, py) = (p.wrapping_mul(0x967a889b), p.wrapping_mul(0x368cc8b7));
        // Plain loops rather than `array::from_fn`, which does not vectorise.
        let mut out = [[0.0f32; 2]; LANES];
        for k in 0..LANES {
            let jx = rand_float(s[k], px);
            let jy = rand_float(s[k], py);
            out[k] = [
                min_below_one((sx[k] as f32 + (sy[k] as f32 + jx) / rows) / m),
                min_below_one((s[k] as f32 + jy) / n),
            ];
        }
        out
    }
}

/// `x` capped just below 1, without NaN handling (one vector instruction).
#[inline(always)]
fn min_below_one(x: f32) -> f32 {
    if x < ONE_BELOW { x } else { ONE_BELOW }
}

/// The largest f32 below 1.
const ONE_BELOW: f32 = 1.0 - f32::EPSILON / 2.0;

/// How far (pixels) a pixel's samples reach past its own square: the tent
/// filter puts them in `[x − ½, x + 1½)` for pixel `x`.
pub const SAMPLE_REACH: f32 = 0.5;

/// Map `u ∈ [0, 1)` to an offset in (−1, 1) distributed as the tent filter
/// `1 − |x|`: sampling the pixel filter by importance, so every sample
/// weighs the same.
#[inline(always)]
pub fn tent(u: f32) -> f32 {
    if u < 0.5 {
        (2.0 * u).sqrt() - 1.0
    } else {
        1.0 - (2.0 - 2.0 * u).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cmj_is_stratified_in_both_projections() {
        for n in [1u32, 4, 7, 16, 64] {
            let pattern = Cmj::new(n);
            let pts: Vec<[f32; 2]> = (0..n)
                .step_by(LANES)
                .flat_map(|f| pattern.samples(f, 1234))
                .take(n as usize)
                .collect();
            for d in 0..2 {
                let mut cells: Vec<u32> = pts.iter().map(|p| (p[d] * n as f32) as u32).collect();
                cells.sort();
                cells.dedup();
                // y is stratified into n cells exactly; x into n cells when n = m·rows.
                if d == 1 || (n as f32).sqrt().fract() == 0.0 {
                    assert_eq!(cells.len(), n as usize, "n = {n}, dimension {d}");
                }
            }
            assert!(pts.iter().flatten().all(|&v| (0.0..1.0).contains(&v)));
        }
    }

    #[test]
    fn permutations_are_bijections() {
        for l in [1u32, 3, 4, 5, 16, 17, 100] {
            let mut seen = vec![false; l as usize];
            for first in (0..l).step_by(LANES) {
                let mut i: [u32; LANES] = std::array::from_fn(|k| (first + k as u32).min(l - 1));
                permute_lanes(&mut i, l, 0xdeadbeef);
                for k in 0..LANES.min((l - first) as usize) {
                    assert!(!seen[i[k] as usize], "l = {l}: {} twice", i[k]);
                    seen[i[k] as usize] = true;
                }
            }
        }
    }

    #[test]
    fn seeds_differ_per_pixel_and_frame() {
        assert_ne!(pattern_seed(0, 0, 0), pattern_seed(0, 1, 0));
        assert_ne!(pattern_seed(0, 0, 0), pattern_seed(1, 0, 0));
        assert_ne!(pattern_seed(0, 0, 0), pattern_seed(0, 0, 1));
    }

    #[test]
    fn tent_has_the_tent_distribution() {
        // Mean 0 and variance 1/6 for the tent on (−1, 1).
        let n = 100_000;
        let xs: Vec<f32> = (0..n).map(|i| tent((i as f32 + 0.5) / n as f32)).collect();
        let mean = xs.iter().sum::<f32>() / n as f32;
        let var = xs.iter().map(|x| x * x).sum::<f32>() / n as f32;
        assert!(mean.abs() < 1e-4 && (var - 1.0 / 6.0).abs() < 1e-4);
    }
}
