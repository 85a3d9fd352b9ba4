//! `diveplane export-model`: a dorsal-only scenario's model, controller and command as
//! JSON, for the reimplementations in bench/.

use super::load_scenario;
use anyhow::{bail, Result};
use diveplane::vehicle::VehicleModel;
use serde_json::json;
use std::path::Path;

/// Prints the model of the dorsal-only scenario at `path` as JSON.
pub fn command(path: &Path) -> Result<()> {
    let s = load_scenario(path, &[])?;
    let l = &s.closed_loop;
    let Some(controller) = l.depth_law().downcast_ref::<diveplane::control::DorsalOnlyController>() else {
        bail!("{}: export-model supports the dorsal-only controller", path.display());
    };
    let g = controller.gains();
    let epsilon = match g.switching {
        diveplane::control::Switching::Saturation { epsilon } => Some(epsilon),
        diveplane::control::Switching::Sign => None,
    };
    let lambda_c = match *l.command() {
        diveplane::control::CommandGenerator::FourthOrder { lambda, .. } => lambda,
        _ => bail!("{}: export-model supports the fourth-order command", path.display()),
    };
    let v = json!({
        "plant": l.plant().coefficients_json(),
        "controller": {
            "nominal": VehicleModel::new(&s.nominal).coefficients_json(),
            "c_tilde": controller.c_tilde(),
            "c_tilde_order": ["z", "w", "q", "theta"],
            "b": s.analysis.b.as_slice(),
            "lambda": g.lambda,
            "k1": g.k1,
            "k2": g.k2,
            "epsilon": epsilon,
        },
        "command": {"lambda_c": lambda_c, "initial_depth": s.initial[0], "target_depth": s.target_depth()},
        "duration_s": s.sampling.t_end,
        "sample_s": s.sampling.dt,
        "has_waves": l.disturbance().is_some(),
    });
    outln!("{}", serde_json::to_string_pretty(&v)?);
    Ok(())
}
