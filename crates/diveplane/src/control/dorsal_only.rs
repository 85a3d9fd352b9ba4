//! The dorsal-fin-only sliding-mode controller for the non-minimum-phase vehicle,
//! Eq. (44)-(57): its design half. The run-time law (the closed-form Lie terms of
//! Eq. 47-50, the surface of Eq. 52 and the law of Eq. 56) is `diveplane-core`'s
//! [`DorsalOnlyLaw`], which the vehicle computer runs; this module checks the gains and takes
//! C~ and b from the linear analysis of Eq. (40)-(46).

use super::law::{DepthCommand, DepthInput, DepthLaw, Diagnostic, LawError, MAX_SWITCHING};
use super::ControlError;
use crate::analysis::LinearAnalysis;
use crate::vehicle::VehicleModel;
pub use diveplane_core::laws::dorsal_only::{DorsalOnlyGains, DorsalOnlyLaw, DorsalOutput, LieTerms, Switching};

/// The controller of Eq. (56) built on a nominal model: the run-time [`DorsalOnlyLaw`] (which
/// it derefs to), designed and checked.
#[derive(Clone, Debug)]
pub struct DorsalOnlyController {
    law: DorsalOnlyLaw,
}

impl std::ops::Deref for DorsalOnlyController {
    type Target = DorsalOnlyLaw;
    fn deref(&self) -> &DorsalOnlyLaw {
        &self.law
    }
}

impl DorsalOnlyController {
    /// Builds the law from the nominal model and its linear analysis; refuses a
    /// non-Hurwitz Pi(s), epsilon <= 0, negative gains, or a vehicle without the one
    /// right-half-plane zero mu1 that Eq. (42)-(46) are built around (a minimum-phase one).
    pub fn new(model: VehicleModel, analysis: &LinearAnalysis, gains: DorsalOnlyGains) -> Result<Self, ControlError> {
        if let Some(e) = &analysis.design_error {
            return Err(ControlError::NotApplicable { reason: e.to_string() });
        }
        let [l0, l1, l2] = gains.lambda;
        let finite = gains.lambda.iter().all(|v| v.is_finite());
        if !(finite && l0 > 0.0 && l1 > 0.0 && l2 > 0.0 && l2 * l1 > l0) {
            return Err(ControlError::NotHurwitz { l0, l1, l2 });
        }
        crate::param::non_negative("k1", gains.k1)?;
        crate::param::non_negative("k2", gains.k2)?;
        if let Switching::Saturation { epsilon } = gains.switching {
            crate::param::positive("switching.epsilon", epsilon)?;
        }
        if !(gains.min_b_star_fraction >= 0.0 && gains.min_b_star_fraction < 1.0) {
            return Err(ControlError::Param(crate::param::ParamError::requires(
                "min_b_star_fraction",
                "in [0, 1)",
                gains.min_b_star_fraction,
            )));
        }
        let law = DorsalOnlyLaw::new(model.plant().clone(), analysis.c_tilde.into(), analysis.b.into(), gains);
        Ok(Self { law })
    }

    /// The run-time law, as the vehicle computer holds it.
    pub fn law(&self) -> &DorsalOnlyLaw {
        &self.law
    }
}

impl DepthLaw for DorsalOnlyController {
    fn name(&self) -> &'static str {
        self.law.name()
    }
    fn aux_names(&self) -> &'static [&'static str] {
        self.law.aux_names()
    }
    fn diagnostics(&self) -> &'static [Diagnostic] {
        self.law.diagnostics()
    }
    fn command(&self, input: &DepthInput, aux_rates: &mut [f64]) -> Result<DepthCommand, LawError> {
        self.law.command(input, aux_rates)
    }
    fn commands(&self, inputs: &[DepthInput], out: &mut [DepthCommand]) -> Result<(), (usize, LawError)> {
        self.law.commands(inputs, out)
    }
    fn switching(&self, input: &DepthInput, out: &mut [f64; MAX_SWITCHING]) -> usize {
        self.law.switching(input, out)
    }
    fn crossflow_profile(&self) -> Option<&diveplane_core::model::BreadthProfile> {
        self.law.crossflow_profile()
    }
}
