//! `flyby bench`: throughput figures of the ray tracer.
//!
//! The reference setting: 1280×720, 16 samples per pixel, direct light with
//! one shadow ray (no ambient occlusion, no ground), the mesh recentred and
//! scaled to bounding radius 1, the camera at (0, 0.4, 2.5) looking at the
//! origin, 40° vertical field of view.

use super::load_scene;
use flyby::path::{CameraPose, level_frame};
use flyby::render::Renderer;
use flyby::render::accel::{LANES, RayPacket};
use flyby::render::mesh::Mesh;
use flyby::scene::{Light, RenderSettings};
use glam::{DQuat, DVec3, Vec3A};
use rayon::prelude::*;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(clap::Args)]
pub struct BenchArgs {
    /// The OBJ mesh (.obj or .obj.gz). Default: the mesh of scenes/bunny.toml.
    #[arg(long)]
    mesh: Option<PathBuf>,
    #[arg(long, default_value_t = 1280)]
    width: u32,
    #[arg(long, default_value_t = 720)]
    height: u32,
    /// Samples per pixel.
    #[arg(long, default_value_t = 16)]
    samples: u32,
    /// Frames rendered per thread count (the median is reported).
    #[arg(long, default_value_t = 3)]
    frames: usize,
    /// Thread counts to measure, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    threads: Vec<usize>,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

pub fn run(args: BenchArgs) -> anyhow::Result<ExitCode> {
    if cfg!(debug_assertions) {
        eprintln!("warning: this is a debug build; figures are meaningless (use cargo run --release)");
    }
    let mesh_path = match args.mesh {
        Some(p) => p,
        None => load_scene(std::path::Path::new("scenes/bunny.toml"))?.0.mesh.path,
    };
    let t = Instant::now();
    let (mut mesh, _) = Mesh::load(&mesh_path)?;
    let load = t.elapsed();
    mesh.place(&mesh_path, true, Some(1.0))?;
    let settings = RenderSettings {
        width: args.width,
        height: args.height,
        samples: args.samples,
        background: [1.0; 3],
        sky: [0.4; 3],
        ambient_occlusion: false,
        ground: false,
        ground_color: [0.8; 3],
        lights: vec![Light {
            direction: Vec3A::new(-0.5, 1.0, 0.6).normalize().to_array(),
            irradiance: [2.5; 3],
            angular_radius: 0.0,
        }],
    };
    let position = DVec3::new(0.0, 0.4, 2.5);
    let frame = level_frame(position.normalize()).expect("not vertical");
    let pose = CameraPose::from_frame_rotation(position, DQuat::from_mat3(&frame.to_mat3()));
    let fov = 40f64.to_radians();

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
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
        let builds: Vec<f64> = (0..3)
            .map(|_| {
                pool.install(|| Renderer::new(mesh.clone(), &settings, fov))
                    .build_time
                    .as_secs_f64()
            })
            .collect();
        let renderer = pool.install(|| Renderer::new(mesh.clone(), &settings, fov));
        let cam = renderer.camera(pose);
        let accel = &renderer.world.accel;
        let (w, h, spp) = (args.width, args.height, args.samples);
        // Primary rays alone, traced as the renderer traces them: each
        // pixel's samples in packets of LANES.
        let packets: Vec<RayPacket> = (0..w * h)
            .flat_map(|p| (0..spp.div_ceil(LANES as u32)).map(move |c| (p, c)))
            .map(|(p, c)| {
                let mut packet = RayPacket::default();
                for k in 0..(spp - c * LANES as u32).min(LANES as u32) {
                    let s = c * LANES as u32 + k;
                    let off = (s as f32 + 0.5) / spp as f32;
                    packet.set(
                        k as usize,
                        cam.origin,
                        cam.direction((p % w) as f32 + off, (p / w) as f32 + 1.0 - off),
                        0.0,
                        f32::INFINITY,
                    );
                }
                packet
            })
            .collect();
        let primary_rays = f64::from(w * h * spp);
        let mut prim = Vec::new();
        let mut hits = Vec::new();
        for _ in 0..args.frames {
            let t = Instant::now();
            hits = pool.install(|| packets.par_iter().map(|p| accel.closest_packet(p)).collect::<Vec<_>>());
            prim.push(primary_rays / t.elapsed().as_secs_f64() / 1e6);
        }
        // Shadow rays alone, from those hit points towards the light.
        let light = Vec3A::from(settings.lights[0].direction);
        let mut shadow_rays = 0usize;
        let shadow_packets: Vec<RayPacket> = packets
            .iter()
            .zip(&hits)
            .map(|(primary, hit)| {
                let mut packet = RayPacket::default();
                for k in 0..LANES {
                    if hit.t[k].is_finite() {
                        packet.set(k, primary.point(k, hit.t[k]) + light * 1e-4, light, 0.0, f32::INFINITY);
                        shadow_rays += 1;
                    }
                }
                packet
            })
            .collect();
        let mut shadow = Vec::new();
        for _ in 0..args.frames {
            let t = Instant::now();
            let n: u32 = pool.install(|| {
                shadow_packets
                    .par_iter()
                    .map(|p| accel.occluded_packet(p).count_ones())
                    .sum()
            });
            std::hint::black_box(n);
            shadow.push(shadow_rays as f64 / t.elapsed().as_secs_f64() / 1e6);
        }
        // Whole frames, shading included.
        let mut frame_secs = Vec::new();
        for f in 0..args.frames {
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
    }
    Ok(ExitCode::SUCCESS)
}
