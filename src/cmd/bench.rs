//! `flyby bench`: throughput figures of the ray tracer.
//!
//! The reference setting is the peer renderers' workload (Mitsuba 3, Cycles
//! and Embree in the project's shared bench): 1280×720, 16 samples per
//! pixel, the mesh recentred and scaled to bounding radius 1, grey albedo
//! 0.8 with flat normals, the camera at (0, 0.4, 2.5) looking at the origin
//! with a 40° vertical field of view, one directional light of irradiance 3
//! towards normalize(0.5, 1, 0.7), black background, direct light only (one
//! camera ray and one shadow ray per sample).

use super::load_scene;
use flyby::mesh::Mesh;
use flyby::path::{CameraPose, level_frame};
use flyby::render::accel::Accel;
use flyby::render::memory::{available_memory, check_frame_memory};
use flyby::render::{Estimator, Light, MAX_IMAGE_SIDE, RenderSettings, Renderer};
use flyby::scene::MAX_SAMPLES;
use glam::{DQuat, DVec3, Vec3A};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(clap::Args)]
pub struct BenchArgs {
    /// The OBJ mesh (.obj or .obj.gz). Default: the mesh of scenes/bunny.toml.
    #[arg(long)]
    mesh: Option<PathBuf>,
    #[arg(long, default_value_t = 1280, value_parser = clap::value_parser!(u32).range(1..=MAX_IMAGE_SIDE))]
    width: u32,
    #[arg(long, default_value_t = 720, value_parser = clap::value_parser!(u32).range(1..=MAX_IMAGE_SIDE))]
    height: u32,
    /// Samples per pixel.
    #[arg(long, default_value_t = 16, value_parser = clap::value_parser!(u32).range(1..=MAX_SAMPLES))]
    samples: u32,
    /// Frames rendered per thread count (the median is reported).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    frames: u32,
    /// Thread counts to measure, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,2", value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: Vec<u32>,
}

/// The peers' albedo and light irradiance.
const PEER_ALBEDO: f32 = 0.8;
const PEER_IRRADIANCE: f32 = 3.0;
/// The peers' vertical field of view, degrees.
const PEER_FOV_Y_DEG: f64 = 40.0;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Peak resident memory of this process so far, bytes (Linux `VmHWM`).
fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    Some(line.split_whitespace().nth(1)?.parse::<u64>().ok()? * 1024)
}

pub fn run(args: BenchArgs) -> anyhow::Result<ExitCode> {
    check_frame_memory(args.width, args.height, false, available_memory())
        .map_err(|e| anyhow::anyhow!("--width × --height = {} × {} {e}", args.width, args.height))?;
    if cfg!(debug_assertions) {
        eprintln!("warning: this is a debug build; figures are meaningless (use cargo run --release)");
    }
    let mesh_path = match args.mesh {
        Some(p) => p,
        None => load_scene(std::path::Path::new("scenes/bunny.toml"), &[])?.0.mesh.path,
    };
    let t = Instant::now();
    let (mut mesh, _) = Mesh::load(&mesh_path)?;
    let load = t.elapsed();
    // The peers' workload, as in the module doc.
    mesh.place(&mesh_path, flyby::mesh::UpAxis::Y, true, Some(1.0))?;
    mesh.set_color([PEER_ALBEDO; 3]);
    mesh.use_flat_normals();
    let settings = RenderSettings {
        width: args.width,
        height: args.height,
        fov_y: PEER_FOV_Y_DEG.to_radians(),
        samples: args.samples,
        seed: 0,
        sky: [0.0; 3],
        ambient_occlusion: false,
        ground: false,
        ground_color: [0.0; 3],
        lights: vec![Light {
            direction: Vec3A::new(0.5, 1.0, 0.7).normalize().to_array(),
            irradiance: [PEER_IRRADIANCE; 3],
            angular_radius: 0.0,
        }],
        // The peers trace a shadow ray per camera sample; so does the bench.
        estimator: Estimator::BruteForce,
    };
    let position = DVec3::new(0.0, 0.4, 2.5);
    let frame = level_frame(position.normalize()).expect("not vertical");
    let pose = CameraPose::from_frame_rotation(position, DQuat::from_mat3(&frame.to_mat3()));

    println!(
        "mesh {} : {} triangles, loaded in {:.0} ms",
        mesh_path.display(),
        mesh.indices.len(),
        load.as_secs_f64() * 1e3
    );
    println!(
        "{}×{}, {} samples/pixel, 1 shadow ray per hit, {} frames per figure (median)",
        args.width, args.height, args.samples, args.frames
    );
    println!(
        "{:>7} {:>10} {:>15} {:>14} {:>18} {:>9}",
        "threads", "BVH ms", "primary Mray/s", "shadow Mray/s", "M camera samp/s", "frames/s"
    );
    for &threads in &args.threads {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads as usize).build()?;
        let builds: Vec<f64> = (0..3)
            .map(|_| pool.install(|| Accel::build(mesh.triangles())).1.as_secs_f64())
            .collect();
        // The renderer takes the mesh and gives it back at the end, so that
        // the peak memory holds one copy, as a render's does.
        super::release_free_memory();
        let renderer = pool.install(|| Renderer::new(mesh, settings.clone()));
        super::release_free_memory();
        let (w, h, spp) = (args.width, args.height, args.samples);
        let rates = pool
            .install(|| renderer.ray_rates(pose, args.frames))
            .expect("the bench's light has no extent, so it has a grid");
        let prim: Vec<f64> = rates.iter().map(|r| r.primary).collect();
        let shadow: Vec<f64> = rates.iter().map(|r| r.shadow).collect();
        // Whole frames, shading included.
        let mut frame_secs = Vec::new();
        for f in 0..args.frames as usize {
            let t = Instant::now();
            std::hint::black_box(pool.install(|| renderer.render(f, pose)));
            frame_secs.push(t.elapsed().as_secs_f64());
        }
        let fs = median(frame_secs);
        println!(
            "{threads:>7} {:>10.1} {:>15.2} {:>14.2} {:>18.2} {:>9.3}",
            median(builds) * 1e3,
            median(prim),
            median(shadow),
            f64::from(w * h * spp) / fs / 1e6,
            1.0 / fs
        );
        mesh = renderer.into_mesh();
    }
    if let Some(rss) = peak_rss() {
        println!("peak RSS {:.0} MB", rss as f64 / 1e6);
    }
    Ok(ExitCode::SUCCESS)
}
