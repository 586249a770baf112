//! Deterministic sampling: every random number is a hash of
//! (frame, pixel, sample, dimension), so a frame is the same whatever the
//! thread count, tile order or frame range.
//!
//! 2-D samples are Kensler's correlated multi-jittered pattern (Pixar
//! technical memo 13-01, 2013): stratified on a near-square grid and in both
//! 1-D projections, for any sample count.

/// SplitMix64's finaliser: a fast, well-mixed 64-bit hash.
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
    z ^ (z >> 31)
}

/// The pattern seed of one pixel of one frame for one sampling dimension.
pub fn pattern_seed(frame: u64, pixel: u64, dimension: u64) -> u32 {
    let h = mix64(
        mix64(mix64(frame ^ 0x9e3779b97f4a7c15) ^ pixel)
            ^ dimension.wrapping_mul(0xd1b54a32d192ed03),
    );
    (h >> 32) as u32
}

/// Kensler's `permute`: a hashed permutation of `0..l`, `p` its seed.
fn permute(mut i: u32, l: u32, p: u32) -> u32 {
    let mut w = l - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    loop {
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
        i ^= i >> 5;
        if i < l {
            break;
        }
    }
    (i.wrapping_add(p)) % l
}

/// Kensler's `randfloat`: a hashed number in [0, 1).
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
    (i as f32 * (1.0 / 4294967808.0)).min(1.0 - f32::EPSILON / 2.0)
}

/// Sample `s` of `n` of the correlated multi-jittered pattern with seed `p`.
pub fn cmj(s: u32, n: u32, p: u32) -> [f32; 2] {
    let m = (n as f32).sqrt() as u32;
    let m = m.max(1);
    let rows = n.div_ceil(m);
    let s = permute(s, n, p.wrapping_mul(0x51633e2d));
    let sx = permute(s % m, m, p.wrapping_mul(0x68bc21eb));
    let sy = permute(s / m, rows, p.wrapping_mul(0x02e5be93));
    let jx = rand_float(s, p.wrapping_mul(0x967a889b));
    let jy = rand_float(s, p.wrapping_mul(0x368cc8b7));
    [
        ((sx as f32 + (sy as f32 + jx) / rows as f32) / m as f32).min(1.0 - f32::EPSILON / 2.0),
        ((s as f32 + jy) / n as f32).min(1.0 - f32::EPSILON / 2.0),
    ]
}

/// Map `u ∈ [0, 1)` to an offset in (−1, 1) distributed as the tent filter
/// `1 − |x|`: sampling the pixel filter by importance, so every sample
/// weighs the same.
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
            let pts: Vec<[f32; 2]> = (0..n).map(|s| cmj(s, n, 1234)).collect();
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
