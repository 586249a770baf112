//! The mutations: byte edits, and for text, edits of lines and number
//! tokens with the values that break programs; PNG chunks get their CRCs
//! fixed so that decoders look past the checksum.

use super::MAX_INPUT;

/// SplitMix64: a tiny, seedable generator (the inputs must be replayable).
pub(super) struct Rng(pub(super) u64);

impl Rng {
    pub(super) fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    pub(super) fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }

    pub(super) fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

/// Values that break programs, for number tokens.
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "1",
    "-1",
    "2",
    "3",
    "4",
    "0.5",
    "1e300",
    "-1e300",
    "1e-300",
    "1e38",
    "3.5e38",
    "1e20",
    "-1e20",
    "nan",
    "inf",
    "-inf",
    "NaN",
    "1e9",
    "1e-9",
    "65536",
    "32768",
    "32769",
    "4294967296",
    "9223372036854775807",
    "18446744073709551616",
    "-9223372036854775808",
    "1000000",
    "1000001",
    "0.0000001",
    "180",
    "90",
    "-90",
    "360",
    "720",
    "1e",
    ".",
    "-",
    "+5",
    "0x10",
    "1_000",
    "",
];

/// Tokens worth inserting into text.
const TOKENS: &[&str] = &[
    "[",
    "]",
    "{",
    "}",
    "=",
    ",",
    "\"",
    "'",
    "\n",
    "#",
    "/",
    "\\",
    " ",
    "\t",
    "\r\n",
    "\0",
    "é",
    "\u{FFFD}",
    "nan",
    "[[camera.keyframe]]\nposition = [1, 2, 3]\n",
    "orientation = \"free\"\n",
    "roll_deg = 90\n",
    "[camera.orbit]\nradius = 3\nelevation_deg = 10\n",
    "phi_deg = [0, 1, 2]\n",
    "shape_deg = 45\n",
    "f 1 2 3\n",
    "f 1/1/1 2/2/2 3/3/3\n",
    "f -1 -2 -3\n",
    "v 0 0 0\n",
    "vt 0 0\n",
    "vn 0 0 1\n",
    "usemtl a\n",
    "mtllib m.mtl\n",
    "newmtl a\n",
    "Kd 0.5 0.5\n",
    "o x\n",
    "g\n",
    "s 1\n",
    "l 1 2\n",
    "x,y,z\n",
    "qw,qx,qy,qz\n",
    "\"poses\":",
    "\"position\":[1,2,3]",
    "\"orientation\":[1,0,0,0]",
    "null",
    "true",
    "[]",
    "{}",
];

/// Mutate one of `seeds`: a few stacked edits, text-aware when `text`.
pub(super) fn mutate(rng: &mut Rng, seeds: &[Vec<u8>], text: bool) -> Vec<u8> {
    let mut d = rng.pick(seeds).clone();
    for _ in 0..1 + rng.below(4) {
        let len = d.len();
        let at = rng.below(len + 1);
        match rng.below(if text { 11 } else { 6 }) {
            0 if len > 0 => {
                let i = rng.below(len);
                d[i] ^= 1 << rng.below(8);
            }
            1 if len > 0 => {
                let i = rng.below(len);
                d[i] = rng.next() as u8;
            }
            2 if len > 0 => {
                let end = (at + 1 + rng.below(16)).min(len);
                d.drain(at.min(len - 1)..end);
            }
            3 => {
                let bytes: Vec<u8> = (0..1 + rng.below(8)).map(|_| rng.next() as u8).collect();
                d.splice(at..at, bytes);
            }
            4 if len > 0 => {
                let start = rng.below(len);
                let chunk: Vec<u8> = d[start..(start + 1 + rng.below(64)).min(len)].to_vec();
                d.splice(at..at, chunk);
            }
            5 => {
                let other = rng.pick(seeds);
                let from = rng.below(other.len() + 1);
                let chunk = &other[from..(from + rng.below(256)).min(other.len())];
                let end = (at + rng.below(256)).min(len);
                d.splice(at..end, chunk.iter().copied());
            }
            6 => replace_number(rng, &mut d),
            7..=9 => edit_lines(rng, &mut d),
            _ => {
                let token = rng.pick(TOKENS).as_bytes().to_vec();
                d.splice(at..at, token);
            }
        }
    }
    d.truncate(MAX_INPUT);
    d
}

/// Replace one number-like token with one of [`NUMBERS`].
fn replace_number(rng: &mut Rng, d: &mut Vec<u8>) {
    let starts: Vec<usize> = (0..d.len())
        .filter(|&i| d[i].is_ascii_digit() && (i == 0 || !d[i - 1].is_ascii_alphanumeric() && d[i - 1] != b'.'))
        .collect();
    if starts.is_empty() {
        return;
    }
    let mut start = *rng.pick(&starts);
    if start > 0 && d[start - 1] == b'-' {
        start -= 1;
    }
    let end = (start + 1..d.len())
        .find(|&i| !(d[i].is_ascii_alphanumeric() || matches!(d[i], b'.' | b'-' | b'+' | b'_')))
        .unwrap_or(d.len());
    d.splice(start..end, rng.pick(NUMBERS).bytes());
}

/// Duplicate, delete or swap lines (so tables and records come and go).
fn edit_lines(rng: &mut Rng, d: &mut Vec<u8>) {
    let mut lines: Vec<Vec<u8>> = d.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
    let n = lines.len();
    let (i, j) = (rng.below(n), rng.below(n));
    match rng.below(3) {
        0 => {
            let count = 1 + rng.below(3);
            let block: Vec<Vec<u8>> = lines[i..(i + count).min(n)].to_vec();
            for _ in 0..1 + rng.below(3) {
                lines.splice(j..j, block.iter().cloned());
            }
        }
        1 if n > 1 => {
            lines.remove(i);
        }
        _ => lines.swap(i, j),
    }
    *d = lines.join(&b'\n');
}

/// Recompute every PNG chunk's CRC, so that mutations reach the decoders.
pub(super) fn fix_png_crcs(d: &mut [u8]) {
    let mut at = 8;
    while at + 12 <= d.len() {
        let len = u32::from_be_bytes(d[at..at + 4].try_into().unwrap()) as usize;
        let Some(end) = (at + 8).checked_add(len).filter(|&e| e + 4 <= d.len()) else {
            return;
        };
        let crc = crc32fast::hash(&d[at + 4..end]);
        d[end..end + 4].copy_from_slice(&crc.to_be_bytes());
        at = end + 4;
    }
}
