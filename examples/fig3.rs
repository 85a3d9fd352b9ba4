//! Runs the paper's Fig. 3 (dorsal-only control of the nominal vehicle to 1 m) from its
//! scenario file, then steps the same closed loop by hand, as a user embedding diveplane
//! in a controller test would.
//!
//! `cargo run --release -p diveplane-examples --example fig3`

use diveplane::prelude::*;
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let scenario = Scenario::load(&root.join("scenarios/paper/fig3_nominal.toml"))?;
    let result = scenario.run()?;
    let s = &result.summary;
    println!(
        "Fig. 3: peak camber {:.1} mm (paper 26.3), max depth error {:.2} cm (paper 2.5), settled in {:.1} s",
        s.max_camber_mm,
        s.max_depth_error_m * 100.0,
        s.settling_time_s.unwrap_or(f64::NAN)
    );

    // The same loop, stepped: the step API lands on events and returns every accepted step.
    let closed_loop = scenario.closed_loop.clone();
    let x0 = closed_loop.initial_state(scenario.initial);
    let mut sim = Simulation::new(closed_loop, DormandPrince::new(Tolerances::default()), x0, 40.0);
    let mut steps = 0;
    while let Some(step) = sim.step()? {
        steps += 1;
        if steps % 200 == 0 {
            println!("t = {:6.3} s  z = {:.4} m  theta = {:+.4} rad", step.end.t, step.end.x[0], step.end.x[3]);
        }
    }
    println!("{steps} accepted steps, {:?}", sim.stats());
    Ok(())
}
