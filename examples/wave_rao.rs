//! The passive vehicle's response to regular waves (fins held, no foils) in the
//! relative-velocity formulation (docs/waves.md): the heave RAO (body vertical velocity over
//! the water's at its centre) and the pitch per unit wave slope, by wavelength and heading,
//! at the vehicle's speed and in the still-water limit.
//!
//! `cargo run --release -p diveplane-examples --example wave_rao [-- vehicles/physical.toml]`

use diveplane::analysis::wave_response;
use diveplane::disturbance::sea::{IrregularSea, SeaBody, SeaState};
use diveplane::prelude::*;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let file = std::env::args().nth(1).map(PathBuf::from).unwrap_or_else(|| root.join("vehicles/physical.toml"));
    let mut params = VehicleParams::load(&file)?;
    let g = params.reference.gravity.value;
    let speed = params.reference.speed.value;
    let radius = params.crossflow.breadth.as_ref().map_or(0.0478, |b| 0.5 * b.value);
    println!(
        "{}: L = {} m, U = {speed} m/s; waves 2 m below the surface (H = 0.02 m, linear)",
        file.display(),
        params.reference.length.value
    );
    println!(
        "{:>10} {:>8} {:>10} {:>10} {:>10} {:>12}",
        "U m/s", "heading", "lambda/L", "omega_e", "heave RAO", "pitch/slope"
    );
    for u in [speed, 0.01] {
        params.reference.speed.value = u;
        let model = VehicleModel::new(&params);
        for heading in [180.0, 90.0, 0.0] {
            for ratio in [20.0, 10.0, 5.0, 3.0, 2.0, 1.5, 1.0] {
                let lambda: f64 = ratio * model.length;
                let omega = (g * 2.0 * PI / lambda).sqrt();
                let train = SeaState::regular(0.02, 2.0 * PI / omega);
                let sea = SeaState { heading_deg: heading, mean_depth_m: 2.0, ..train };
                let body = SeaBody { length_m: model.length, radius_m: radius, gravity_m_s2: g, speed_m_s: u };
                let r = wave_response(&model, &IrregularSea::new(sea, body)?, 0.0)[0];
                println!(
                    "{u:>10.2} {heading:>8.0} {ratio:>10.1} {:>10.3} {:>10.4} {:>12.4}",
                    r.omega_e, r.heave_rao, r.pitch_per_slope
                );
            }
        }
    }
    // At the JONSWAP peaks of the comparison's seas (Tp 3 s and 4 s, head sea).
    params.reference.speed.value = speed;
    let model = VehicleModel::new(&params);
    for tp in [3.0, 4.0] {
        let sea = SeaState { mean_depth_m: 2.0, ..SeaState::regular(0.02, tp) };
        let body = SeaBody { length_m: model.length, radius_m: radius, gravity_m_s2: g, speed_m_s: speed };
        let r = wave_response(&model, &IrregularSea::new(sea, body)?, 0.0)[0];
        println!(
            "peak period {tp} s, head sea at U = {speed} m/s: heave RAO {:.3}, pitch/slope {:.3}, omega_e {:.2} rad/s",
            r.heave_rao, r.pitch_per_slope, r.omega_e
        );
    }
    Ok(())
}
