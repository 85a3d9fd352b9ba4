//! Linear analysis of the design model (Eq. 40-43), and the passive vehicle's response
//! to linear waves, and the closed-loop margins of the linear depth laws.

pub mod closed_loop;
mod linear;
pub mod sampled;
mod waves;

pub use linear::{analyze, analyze_plant, AnalysisError, LinearAnalysis};
pub use waves::{plant_jacobian, wave_response, WaveResponse};
