//! Simulation engine: steppers (RK4, Dormand-Prince 5(4)), the sampling loop with
//! events, the dorsal-only closed loop of the paper's simulations, and the combined
//! dorsal + caudal loop.

pub mod combined_loop;
pub mod dorsal_loop;
pub mod driver;
pub mod integrator;

pub use dorsal_loop::{DorsalLoop, Sample, LOOP_STATES};
pub use driver::{integrate, Monitored, Sampling, SimError};
pub use integrator::{DormandPrince, OdeSystem, Rk4, StepStats, Stepper, Tolerances};
