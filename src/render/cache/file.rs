//! The shading cache as a file: what one bake computed, for every shard of
//! a farm to reuse instead of baking it again.
//!
//! A value depends only on its point, the geometry and the shading, so a
//! file holds exactly the bits a render would compute, and frames rendered
//! with it are identical to frames rendered without. Three fingerprints
//! (SHA-256) say what the values were computed for: the geometry (mesh
//! positions, normals, triangles and the ground), the shading (sky, lights,
//! ground colour, occlusion, seed) and the plan (every lattice's
//! resolutions, which follow the camera path, the field of view and the
//! frame size). A file whose fingerprints differ from the render's is
//! refused, as is one from another flyby version.
//!
//! Layout, little-endian:
//!
//! ```text
//! MAGIC (16 bytes) | FORMAT u32 | header length u32 | header (JSON)
//! | vertices: count u32, then per baked slot: slot u32, value 6 × f32 (the
//!   lights' shadowing in RGB, then the sky's)
//! | triangles' lattices: count u32, then per baked lattice: slot u32,
//!   resolution u8, (r + 1)(r + 2)/2 values (3 at resolution 1)
//! | ground tiles: count u32, then per baked tile: tile u32, resolution u8, (q + 1)² values
//! | SHA-256 of everything before it (32 bytes)
//! ```

use super::{Lattice, ShadingCache, Value};
use crate::render::world::World;
use sha2::{Digest, Sha256};

/// The first bytes of every cache file.
const MAGIC: &[u8; 16] = b"flyby shading\x00\x00\x00";
/// The layout's version; a file of another is refused.
const FORMAT: u32 = 3;
const DIGEST: usize = 32;

/// What a cache's values were computed for, each as a SHA-256 in hex.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct CacheFingerprint {
    /// The mesh's positions, normals and triangles, and the ground.
    pub geometry: String,
    /// The sky, the lights, the ground's colour, occlusion and the seed.
    pub shading: String,
    /// Every lattice's resolutions (the camera path, field of view and frame size).
    pub plan: String,
}

/// The header of a cache file.
#[derive(serde::Serialize, serde::Deserialize)]
struct Header {
    /// The flyby version that wrote it.
    flyby: String,
    /// What the caller says it was baked from (a scene file).
    source: String,
    fingerprint: CacheFingerprint,
}

/// Why a cache file cannot be used.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum CacheFileError {
    /// The render has no shading cache to fill.
    #[error("this render does not cache its shading (the brute-force estimator)")]
    Unused,
    /// Not a cache file at all.
    #[error("it is not a flyby shading cache")]
    NotACache,
    /// Another layout.
    #[error("it is in shading cache format {found}; this flyby reads format {FORMAT}")]
    Format {
        /// The file's format.
        found: u32,
    },
    /// Cut short or changed since it was written.
    #[error("it is truncated or damaged (its checksum does not match)")]
    Damaged,
    /// Sound, but its values do not fit this cache's lattices.
    #[error("its values do not fit this scene's lattices")]
    Misfit,
    /// Written by another flyby version, whose values may differ.
    #[error("it was baked by flyby {found}; this is flyby {}", env!("CARGO_PKG_VERSION"))]
    Version {
        /// The version that baked it.
        found: String,
    },
    /// Baked for something else.
    #[error("it was baked from {baked_from} for another {}", .differs.join(", "))]
    Mismatch {
        /// What the header names as its source.
        baked_from: String,
        /// Which fingerprints differ: "geometry", "shading", "plan".
        differs: Vec<&'static str>,
    },
}

/// Whether `head`, a file's first bytes, begins as a cache file does.
pub fn is_cache_file(head: &[u8]) -> bool {
    head.starts_with(MAGIC)
}

/// Check everything of a cache file but what it was baked for: that it is
/// one, of this format and flyby version, whole and unchanged.
pub fn check_cache_file(bytes: &[u8]) -> Result<(), CacheFileError> {
    read_header(bytes).map(|_| ())
}

/// A sound file's header, and a reader at the start of its values.
fn read_header(bytes: &[u8]) -> Result<(Header, Reader<'_>), CacheFileError> {
    if !is_cache_file(bytes) {
        return Err(CacheFileError::NotACache);
    }
    let mut head = Reader(&bytes[MAGIC.len()..]);
    let format = head.u32()?;
    if format != FORMAT {
        return Err(CacheFileError::Format { found: format });
    }
    if bytes.len() < MAGIC.len() + 8 + DIGEST {
        return Err(CacheFileError::Damaged);
    }
    let (content, digest) = bytes.split_at(bytes.len() - DIGEST);
    if Sha256::digest(content).as_slice() != digest {
        return Err(CacheFileError::Damaged);
    }
    let mut r = Reader(&content[MAGIC.len() + 4..]);
    let length = r.u32()? as usize;
    let header: Header = serde_json::from_slice(r.take(length)?).map_err(|_| CacheFileError::Damaged)?;
    if header.flyby != env!("CARGO_PKG_VERSION") {
        return Err(CacheFileError::Version { found: header.flyby });
    }
    Ok((header, r))
}

fn sha256_hex(parts: impl FnOnce(&mut Sha256)) -> String {
    let mut h = Sha256::new();
    parts(&mut h);
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// Reads the body of a file, failing as damaged past its end.
struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], CacheFileError> {
        if self.0.len() < n {
            return Err(CacheFileError::Damaged);
        }
        let (head, rest) = self.0.split_at(n);
        self.0 = rest;
        Ok(head)
    }
    fn u32(&mut self) -> Result<u32, CacheFileError> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("4 bytes")))
    }
    fn values(&mut self, n: usize) -> Result<Box<[Value]>, CacheFileError> {
        const SIZE: usize = size_of::<Value>();
        let bytes = self.take(n * SIZE)?;
        let values: Box<[Value]> = bytes
            .chunks_exact(SIZE)
            .map(|c| std::array::from_fn(|k| f32::from_le_bytes(c[4 * k..4 * k + 4].try_into().expect("4 bytes"))))
            .collect();
        if values.iter().flatten().all(|v| v.is_finite()) {
            Ok(values)
        } else {
            Err(CacheFileError::Damaged)
        }
    }
}

fn put_values(out: &mut Vec<u8>, values: &[Value]) {
    for v in values.iter().flatten() {
        out.extend_from_slice(&v.to_le_bytes());
    }
}

/// The number of values of a triangle's lattice of resolution `r`.
fn triangle_values(r: u32) -> usize {
    if r == 1 { 3 } else { ((r + 1) * (r + 2) / 2) as usize }
}

impl ShadingCache {
    /// The fingerprints of this cache's values: `shading` names the shading
    /// settings as the caller renders them (each float exactly).
    pub(in crate::render) fn fingerprint(&self, world: &World, shading: &str) -> CacheFingerprint {
        let mesh = &world.mesh;
        let geometry = sha256_hex(|h| {
            for p in mesh.positions.iter().chain(&mesh.normals) {
                for c in p.to_array() {
                    h.update(c.to_le_bytes());
                }
            }
            for t in &mesh.indices {
                for i in t {
                    h.update(i.to_le_bytes());
                }
            }
            if let Some((y, reach)) = world.ground_extent() {
                h.update(y.to_le_bytes());
                h.update(reach.to_le_bytes());
            }
        });
        let plan = sha256_hex(|h| {
            for r in self
                .resolution
                .iter()
                .chain(self.ground.iter().flat_map(|g| &g.resolution))
            {
                h.update(r);
            }
        });
        CacheFingerprint {
            geometry,
            shading: sha256_hex(|h| h.update(shading.as_bytes())),
            plan,
        }
    }

    /// Every value baked so far, as a file (see the module's doc), its
    /// header naming `source` and `fingerprint`.
    pub(in crate::render) fn to_bytes(&self, fingerprint: CacheFingerprint, source: &str) -> Vec<u8> {
        let header = serde_json::to_vec(&Header {
            flyby: env!("CARGO_PKG_VERSION").to_string(),
            source: source.to_string(),
            fingerprint,
        })
        .expect("a header serialises");
        let mut out = Vec::new();
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT.to_le_bytes());
        out.extend_from_slice(&(header.len() as u32).to_le_bytes());
        out.extend_from_slice(&header);
        let vertices: Vec<(usize, &Value)> = self
            .vertices
            .iter()
            .enumerate()
            .filter_map(|(k, v)| Some((k, v.get()?)))
            .collect();
        out.extend_from_slice(&(vertices.len() as u32).to_le_bytes());
        for (k, v) in vertices {
            out.extend_from_slice(&(k as u32).to_le_bytes());
            put_values(&mut out, std::slice::from_ref(v));
        }
        let ground = self.ground.iter().flat_map(|g| &g.tiles);
        for lattices in [self.lattices.iter().collect::<Vec<_>>(), ground.collect()] {
            let baked: Vec<(usize, &Lattice)> = lattices
                .iter()
                .enumerate()
                .filter_map(|(k, l)| Some((k, l.get()?)))
                .collect();
            out.extend_from_slice(&(baked.len() as u32).to_le_bytes());
            for (k, l) in baked {
                out.extend_from_slice(&(k as u32).to_le_bytes());
                out.push(l.resolution);
                put_values(&mut out, &l.values);
            }
        }
        let digest = Sha256::digest(&out);
        out.extend_from_slice(&digest);
        out
    }

    /// Fill this cache with the values of a file made by [`Self::to_bytes`]
    /// for `fingerprint`; the number of points it held. Nothing is filled
    /// unless the whole file is sound.
    pub(in crate::render) fn load(
        &self,
        bytes: &[u8],
        fingerprint: &CacheFingerprint,
    ) -> Result<usize, CacheFileError> {
        let (header, mut r) = read_header(bytes)?;
        let theirs = &header.fingerprint;
        let differs: Vec<&'static str> = [
            ("geometry", theirs.geometry == fingerprint.geometry),
            ("shading", theirs.shading == fingerprint.shading),
            ("plan", theirs.plan == fingerprint.plan),
        ]
        .into_iter()
        .filter_map(|(name, same)| (!same).then_some(name))
        .collect();
        if !differs.is_empty() {
            return Err(CacheFileError::Mismatch {
                baked_from: header.source,
                differs,
            });
        }
        // Read it all before filling anything. Past a sound checksum, a
        // value that does not fit was written for other lattices.
        let mut parse = || -> Result<_, CacheFileError> {
            let mut vertices = Vec::new();
            for _ in 0..r.u32()? {
                let slot = r.u32()? as usize;
                let value = r.values(1)?[0];
                if slot >= self.vertices.len() {
                    return Err(CacheFileError::Misfit);
                }
                vertices.push((slot, value));
            }
            let tiles: &[[u8; 2]] = self.ground.as_ref().map_or(&[], |g| &g.resolution);
            let mut lattices: [Vec<(usize, Lattice)>; 2] = Default::default();
            for (kind, found) in lattices.iter_mut().enumerate() {
                for _ in 0..r.u32()? {
                    let slot = r.u32()? as usize;
                    let resolution = r.take(1)?[0];
                    // A lattice is at its slot's planned or refined resolution.
                    let planned = if kind == 0 {
                        self.resolution.get(slot / 2)
                    } else {
                        tiles.get(slot)
                    };
                    if planned.is_none_or(|p| !p.contains(&resolution)) || resolution == 0 {
                        return Err(CacheFileError::Misfit);
                    }
                    let q = u32::from(resolution);
                    let n = if kind == 0 {
                        triangle_values(q)
                    } else {
                        ((q + 1) * (q + 1)) as usize
                    };
                    found.push((
                        slot,
                        Lattice {
                            resolution,
                            values: r.values(n)?,
                        },
                    ));
                }
            }
            if !r.0.is_empty() {
                return Err(CacheFileError::Misfit);
            }
            Ok((vertices, lattices))
        };
        let (vertices, lattices) = parse().map_err(|e| match e {
            CacheFileError::Damaged => CacheFileError::Misfit,
            e => e,
        })?;
        let points = vertices.len()
            + lattices[0]
                .iter()
                .map(|(_, l)| l.values.len().saturating_sub(3))
                .sum::<usize>()
            + lattices[1].iter().map(|(_, l)| l.values.len()).sum::<usize>();
        for (slot, value) in vertices {
            let _ = self.vertices[slot].set(value);
        }
        let [triangles, ground] = lattices;
        for (slot, l) in triangles {
            let _ = self.lattices[slot].set(l);
        }
        if let Some(g) = &self.ground {
            for (slot, l) in ground {
                let _ = g.tiles[slot].set(l);
            }
        }
        Ok(points)
    }
}
