//! The autopilot image: everything a vehicle computer needs to build an [`Autopilot`], as
//! one versioned, checksummed block of bytes that the design side writes (the `diveplane`
//! command line's `export-autopilot`) and the vehicle reads (the C interface's
//! `dp_autopilot_init`), with no allocator on either side.
//!
//! # Format, version 1
//! All fields little-endian: `f64` as its IEEE 754 bits, `u32` unsigned. Offsets in bytes.
//! ```text
//! header      0  magic "DPAP"
//!             4  u32 format version (1)
//!             8  u32 total length L of the image, header and checksum included
//!            12  u32 flags, 0 in version 1
//! timing     16  f64 control period T (s)
//!            24  f64 camber limit (m; +inf for none)
//!            32  f64 x of the pressure port (m, positive towards the nose)
//! plant      40  17 f64: speed, mass, weight, x_gb, z_gb, z_delta, m_delta, theta_max,
//!                z_w, z_q_net, m_w, m_q_net, mass_inv[0][0], [0][1], [1][0], [1][1],
//!                half_rho_cd (the fields of PlantModel, in that order)
//!           176  u32 n, the breadth stations; u32 0
//!           184  n pairs (f64 x, f64 b), tail first
//! law            u32 law tag; u32 byte length of the law's body; the body
//! estimator      u32 estimator tag; u32 byte length of its body; the body
//! checksum  L-4  u32 CRC-32 (IEEE 802.3, reflected, as zlib's crc32) of bytes 0..L-4
//! ```
//! Law bodies by tag:
//! - [`LAW_DORSAL_ONLY`] (Eq. 56), 128 bytes: c_tilde\[4\], b\[4\], lambda\[3\] (lambda_0,
//!   lambda_1, lambda_2), k1, k2, epsilon (0 for sgn), min_b_star_fraction as f64; then u32
//!   switching (0 = sgn, 1 = sat(S/epsilon)) and u32 anti_windup (0 or 1).
//!
//! Estimator bodies by tag ([`ESTIMATOR_TRUE_STATE`] is reserved and refused: a vehicle
//! has no true state):
//! - [`ESTIMATOR_EKF`], 104 bytes: the twelve f64 fields of [`EkfSettings`] in declaration
//!   order, u32 rk4_substeps, u32 0;
//! - [`ESTIMATOR_WAVE_FILTER`], 128 bytes: the EKF body, then f64
//!   wave_peak_frequency_rad_s, wave_damping, wave_std_m.
//!
//! A reader refuses a short buffer, a wrong magic, another version, a checksum that does not
//! match, an unknown tag, a body of the wrong length, a nonzero reserved field and values the
//! autopilot would refuse, each with its own [`ImageError`]. Bytes after the image's length
//! L are ignored, so an image can be read straight from a larger flash sector. A new law or
//! estimator takes a new tag in the same version; a change to an existing layout takes a new
//! version.

use crate::autopilot::{Autopilot, AutopilotError};
use crate::estimation::{Ekf, EkfSettings, OnboardEstimator, SettingsError, WaveFilter, WaveFilterSettings};
use crate::law::{DepthCommand, DepthInput, DepthLaw, Diagnostic, LawError, MAX_SWITCHING};
use crate::laws::{DorsalOnlyGains, DorsalOnlyLaw, Switching};
use crate::model::{BreadthProfile, PlantModel, ProfileError, MAX_STATIONS};
use core::fmt;

/// The first four bytes of every image.
pub const MAGIC: [u8; 4] = *b"DPAP";
/// The format version this code writes and the only one it reads.
pub const FORMAT_VERSION: u32 = 1;
/// Bytes before the body: magic, version, length, flags.
pub const HEADER_LEN: usize = 16;
/// Bytes of the trailing CRC-32.
pub const CHECKSUM_LEN: usize = 4;
/// The law tag of the dorsal-only sliding-mode law of Eq. (56).
pub const LAW_DORSAL_ONLY: u32 = 1;
/// The estimator tag reserved for the simulator's true state, which a vehicle refuses.
pub const ESTIMATOR_TRUE_STATE: u32 = 0;
/// The estimator tag of the extended Kalman filter.
pub const ESTIMATOR_EKF: u32 = 1;
/// The estimator tag of the EKF with the wave oscillator.
pub const ESTIMATOR_WAVE_FILTER: u32 = 2;

const PLANT_F64S: usize = 17;
const DORSAL_BODY_LEN: usize = 15 * 8 + 2 * 4;
const EKF_BODY_LEN: usize = 12 * 8 + 2 * 4;
const WAVE_BODY_LEN: usize = EKF_BODY_LEN + 3 * 8;

/// The largest image this format can describe (every breadth station in use and the
/// largest law and estimator bodies): a buffer this long always holds [`AutopilotImage::to_bytes`].
pub const MAX_IMAGE_LEN: usize =
    HEADER_LEN + 16 + PLANT_F64S * 8 + 8 + MAX_STATIONS * 16 + 8 + DORSAL_BODY_LEN + 8 + WAVE_BODY_LEN + CHECKSUM_LEN;

/// The depth law an image describes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LawImage {
    /// The dorsal-only law of Eq. (56) on the image's plant.
    DorsalOnly {
        /// C~ (Eq. 44), state order.
        c_tilde: [f64; 4],
        /// The camber column b (Eq. 6), state order.
        b: [f64; 4],
        /// The gains and options.
        gains: DorsalOnlyGains,
    },
}

/// The estimator an image describes (never the true state).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EstimatorImage {
    /// The EKF on the image's plant.
    Ekf(EkfSettings),
    /// The wave filter on the image's plant.
    WaveFilter(WaveFilterSettings),
}

/// Everything needed to build an [`Autopilot`]: the plant (the law's nominal model and the
/// estimator's process model), the law, the estimator, the period and the camber limit.
#[derive(Clone, Debug, PartialEq)]
pub struct AutopilotImage {
    /// The nominal plant.
    pub plant: PlantModel,
    /// The law.
    pub law: LawImage,
    /// The estimator.
    pub estimator: EstimatorImage,
    /// The control period T (s).
    pub period_s: f64,
    /// The camber limit (m; infinite for none).
    pub camber_max_m: f64,
    /// Where the pressure port is (m, positive towards the nose): depth readings are moved
    /// to the centre with the measured pitch ([`Autopilot::with_depth_port`]).
    pub depth_port_x_m: f64,
}

/// The law an image builds: one variant per law tag, stepped through [`DepthLaw`].
#[derive(Clone, Debug)]
pub enum ImageLaw {
    /// Eq. (56).
    DorsalOnly(DorsalOnlyLaw),
}

impl DepthLaw for ImageLaw {
    fn name(&self) -> &'static str {
        match self {
            Self::DorsalOnly(l) => l.name(),
        }
    }
    fn aux_names(&self) -> &'static [&'static str] {
        match self {
            Self::DorsalOnly(l) => l.aux_names(),
        }
    }
    fn initial_aux(&self, aux: &mut [f64]) {
        match self {
            Self::DorsalOnly(l) => l.initial_aux(aux),
        }
    }
    fn adapted(&self) -> &'static [usize] {
        match self {
            Self::DorsalOnly(l) => l.adapted(),
        }
    }
    fn diagnostics(&self) -> &'static [Diagnostic] {
        match self {
            Self::DorsalOnly(l) => l.diagnostics(),
        }
    }
    fn command(&self, input: &DepthInput, aux_rates: &mut [f64]) -> Result<DepthCommand, LawError> {
        match self {
            Self::DorsalOnly(l) => l.command(input, aux_rates),
        }
    }
    fn commands(&self, inputs: &[DepthInput], out: &mut [DepthCommand]) -> Result<(), (usize, LawError)> {
        match self {
            Self::DorsalOnly(l) => l.commands(inputs, out),
        }
    }
    fn switching(&self, input: &DepthInput, out: &mut [f64; MAX_SWITCHING]) -> usize {
        match self {
            Self::DorsalOnly(l) => l.switching(input, out),
        }
    }
    fn crossflow_profile(&self) -> Option<&BreadthProfile> {
        match self {
            Self::DorsalOnly(l) => l.crossflow_profile(),
        }
    }
}

/// The autopilot an image builds.
pub type ImageAutopilot = Autopilot<ImageLaw, OnboardEstimator>;

impl AutopilotImage {
    /// The image of a built dorsal-only law (its nominal model becomes the plant), with
    /// `estimator`, period `period_s` (s) and camber limit `camber_max_m` (m).
    pub fn dorsal_only(law: &DorsalOnlyLaw, estimator: EstimatorImage, period_s: f64, camber_max_m: f64) -> Self {
        Self {
            plant: law.model().clone(),
            law: LawImage::DorsalOnly { c_tilde: law.c_tilde(), b: law.b(), gains: *law.gains() },
            estimator,
            period_s,
            camber_max_m,
            depth_port_x_m: 0.0,
        }
    }

    /// The image's length in bytes.
    pub fn encoded_len(&self) -> usize {
        let law = match self.law {
            LawImage::DorsalOnly { .. } => DORSAL_BODY_LEN,
        };
        let est = match self.estimator {
            EstimatorImage::Ekf(_) => EKF_BODY_LEN,
            EstimatorImage::WaveFilter(_) => WAVE_BODY_LEN,
        };
        HEADER_LEN
            + 24
            + PLANT_F64S * 8
            + 8
            + self.plant.profile.stations().len() * 16
            + 8
            + law
            + 8
            + est
            + CHECKSUM_LEN
    }

    /// Writes the image to the front of `out` and returns its length; refuses a buffer
    /// shorter than [`Self::encoded_len`] and leaves it untouched.
    pub fn to_bytes(&self, out: &mut [u8]) -> Result<usize, ImageError> {
        let len = self.encoded_len();
        if out.len() < len {
            return Err(ImageError::BufferTooSmall { needed: len });
        }
        let mut w = Writer { buf: &mut out[..len], pos: 0 };
        w.bytes(&MAGIC);
        w.u32(FORMAT_VERSION);
        w.u32(len as u32);
        w.u32(0);
        w.f64(self.period_s);
        w.f64(self.camber_max_m);
        w.f64(self.depth_port_x_m);
        for v in plant_fields(&self.plant) {
            w.f64(v);
        }
        let stations = self.plant.profile.stations();
        w.u32(stations.len() as u32);
        w.u32(0);
        for &(x, b) in stations {
            w.f64(x);
            w.f64(b);
        }
        match self.law {
            LawImage::DorsalOnly { c_tilde, b, gains } => {
                w.u32(LAW_DORSAL_ONLY);
                w.u32(DORSAL_BODY_LEN as u32);
                for v in c_tilde.into_iter().chain(b).chain(gains.lambda) {
                    w.f64(v);
                }
                w.f64(gains.k1);
                w.f64(gains.k2);
                let (switching, epsilon) = match gains.switching {
                    Switching::Sign => (0, 0.0),
                    Switching::Saturation { epsilon } => (1, epsilon),
                };
                w.f64(epsilon);
                w.f64(gains.min_b_star_fraction);
                w.u32(switching);
                w.u32(gains.anti_windup as u32);
            }
        }
        match self.estimator {
            EstimatorImage::Ekf(s) => {
                w.u32(ESTIMATOR_EKF);
                w.u32(EKF_BODY_LEN as u32);
                write_ekf(&mut w, &s);
            }
            EstimatorImage::WaveFilter(s) => {
                w.u32(ESTIMATOR_WAVE_FILTER);
                w.u32(WAVE_BODY_LEN as u32);
                write_ekf(&mut w, &s.ekf);
                w.f64(s.wave_peak_frequency_rad_s);
                w.f64(s.wave_damping);
                w.f64(s.wave_std_m);
            }
        }
        let crc = crc32(&w.buf[..len - CHECKSUM_LEN]);
        w.u32(crc);
        debug_assert_eq!(w.pos, len);
        Ok(len)
    }

    /// Reads an image from the front of `bytes` (see the [module doc](self) for what is
    /// refused). The values are checked as the autopilot would check them, so that
    /// [`Self::build`] of a read image fails only where the law itself cannot be set up.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, ImageError> {
        if bytes.len() < HEADER_LEN + CHECKSUM_LEN {
            return Err(ImageError::Truncated { needed: HEADER_LEN + CHECKSUM_LEN, got: bytes.len() });
        }
        if bytes[..4] != MAGIC {
            return Err(ImageError::BadMagic);
        }
        let version = le_u32(&bytes[4..8]);
        if version != FORMAT_VERSION {
            return Err(ImageError::UnsupportedVersion(version));
        }
        let len = le_u32(&bytes[8..12]) as usize;
        if len < HEADER_LEN + CHECKSUM_LEN {
            return Err(ImageError::Malformed("the length in the header is shorter than the header"));
        }
        if bytes.len() < len {
            return Err(ImageError::Truncated { needed: len, got: bytes.len() });
        }
        let stored = le_u32(&bytes[len - CHECKSUM_LEN..len]);
        let computed = crc32(&bytes[..len - CHECKSUM_LEN]);
        if stored != computed {
            return Err(ImageError::ChecksumMismatch { stored, computed });
        }
        let mut r = Reader { buf: &bytes[..len - CHECKSUM_LEN], pos: 12 };
        if r.u32()? != 0 {
            return Err(ImageError::Malformed("the header's flags are not zero"));
        }
        let period_s = r.f64()?;
        let camber_max_m = r.f64()?;
        let depth_port_x_m = r.f64()?;
        if !depth_port_x_m.is_finite() {
            return Err(ImageError::InvalidValue("the pressure port's position is not finite"));
        }
        if !(period_s > 0.0 && period_s.is_finite()) {
            return Err(ImageError::InvalidValue("the control period must be positive and finite"));
        }
        if !(camber_max_m > 0.0) {
            return Err(ImageError::InvalidValue("the camber limit must be positive (infinite for none)"));
        }
        let mut f = [0.0; PLANT_F64S];
        for v in &mut f {
            *v = r.f64()?;
        }
        if !f.iter().all(|v| v.is_finite()) {
            return Err(ImageError::InvalidValue("a plant coefficient is not finite"));
        }
        let n = r.u32()? as usize;
        if r.u32()? != 0 {
            return Err(ImageError::Malformed("the reserved word after the station count is not zero"));
        }
        if n > MAX_STATIONS {
            return Err(ImageError::Profile(ProfileError::TooManyStations(n)));
        }
        let mut stations = [(0.0, 0.0); MAX_STATIONS];
        for s in &mut stations[..n] {
            *s = (r.f64()?, r.f64()?);
        }
        let profile = BreadthProfile::from_stations(&stations[..n]).map_err(ImageError::Profile)?;
        let plant = PlantModel {
            speed: f[0],
            mass: f[1],
            weight: f[2],
            x_gb: f[3],
            z_gb: f[4],
            z_delta: f[5],
            m_delta: f[6],
            theta_max: f[7],
            z_w: f[8],
            z_q_net: f[9],
            m_w: f[10],
            m_q_net: f[11],
            mass_inv: [[f[12], f[13]], [f[14], f[15]]],
            half_rho_cd: f[16],
            profile,
        };
        let law = read_law(&mut r)?;
        let estimator = read_estimator(&mut r)?;
        if r.pos != r.buf.len() {
            return Err(ImageError::Malformed("bytes left over between the estimator and the checksum"));
        }
        Ok(Self { plant, law, estimator, period_s, camber_max_m, depth_port_x_m })
    }

    /// Builds the autopilot the image describes, its estimator at the zero state (call
    /// [`Autopilot::reset`] with the vehicle's initial state).
    pub fn build(&self) -> Result<ImageAutopilot, ImageError> {
        let law = match self.law {
            LawImage::DorsalOnly { c_tilde, b, gains } => {
                check_dorsal_gains(&gains)?;
                ImageLaw::DorsalOnly(DorsalOnlyLaw::new(self.plant.clone(), c_tilde, b, gains))
            }
        };
        let x0 = [0.0; 4];
        let estimator = match self.estimator {
            EstimatorImage::Ekf(s) => {
                OnboardEstimator::Ekf(Ekf::new(self.plant.clone(), s, x0).map_err(ImageError::Settings)?)
            }
            EstimatorImage::WaveFilter(s) => {
                OnboardEstimator::WaveFilter(WaveFilter::new(self.plant.clone(), s, x0).map_err(ImageError::Settings)?)
            }
        };
        Autopilot::new(law, estimator, self.period_s, self.camber_max_m)
            .and_then(|a| a.with_depth_port(self.depth_port_x_m))
            .map_err(ImageError::Autopilot)
    }
}

fn plant_fields(p: &PlantModel) -> [f64; PLANT_F64S] {
    [
        p.speed,
        p.mass,
        p.weight,
        p.x_gb,
        p.z_gb,
        p.z_delta,
        p.m_delta,
        p.theta_max,
        p.z_w,
        p.z_q_net,
        p.m_w,
        p.m_q_net,
        p.mass_inv[0][0],
        p.mass_inv[0][1],
        p.mass_inv[1][0],
        p.mass_inv[1][1],
        p.half_rho_cd,
    ]
}

fn ekf_fields(s: &EkfSettings) -> [f64; 12] {
    [
        s.initial_std_depth_m,
        s.initial_std_heave_velocity_m_s,
        s.initial_std_pitch_rate_rad_s,
        s.initial_std_pitch_rad,
        s.process_noise_depth_m2_s,
        s.process_noise_heave_velocity_m2_s3,
        s.process_noise_pitch_rate_rad2_s3,
        s.process_noise_pitch_rad2_s,
        s.sigma_depth_m,
        s.sigma_pitch_rad,
        s.sigma_pitch_rate_rad_s,
        s.sigma_heave_velocity_m_s,
    ]
}

fn write_ekf(w: &mut Writer, s: &EkfSettings) {
    for v in ekf_fields(s) {
        w.f64(v);
    }
    w.u32(s.rk4_substeps);
    w.u32(0);
}

fn read_ekf(r: &mut Reader) -> Result<EkfSettings, ImageError> {
    let mut f = [0.0; 12];
    for v in &mut f {
        *v = r.f64()?;
    }
    let rk4_substeps = r.u32()?;
    if r.u32()? != 0 {
        return Err(ImageError::Malformed("the EKF body's reserved word is not zero"));
    }
    let s = EkfSettings {
        initial_std_depth_m: f[0],
        initial_std_heave_velocity_m_s: f[1],
        initial_std_pitch_rate_rad_s: f[2],
        initial_std_pitch_rad: f[3],
        process_noise_depth_m2_s: f[4],
        process_noise_heave_velocity_m2_s3: f[5],
        process_noise_pitch_rate_rad2_s3: f[6],
        process_noise_pitch_rad2_s: f[7],
        sigma_depth_m: f[8],
        sigma_pitch_rad: f[9],
        sigma_pitch_rate_rad_s: f[10],
        sigma_heave_velocity_m_s: f[11],
        rk4_substeps,
    };
    s.validate().map_err(ImageError::Settings)?;
    Ok(s)
}

fn read_law(r: &mut Reader) -> Result<LawImage, ImageError> {
    let tag = r.u32()?;
    let len = r.u32()? as usize;
    match tag {
        LAW_DORSAL_ONLY => {
            if len != DORSAL_BODY_LEN {
                return Err(ImageError::Malformed("the dorsal-only law's body is not 128 bytes"));
            }
            let mut f = [0.0; 15];
            for v in &mut f {
                *v = r.f64()?;
            }
            let switching = match (r.u32()?, f[13]) {
                (0, _) => Switching::Sign,
                (1, epsilon) => Switching::Saturation { epsilon },
                _ => return Err(ImageError::Malformed("the switching function is neither 0 (sgn) nor 1 (sat)")),
            };
            let anti_windup = match r.u32()? {
                0 => false,
                1 => true,
                _ => return Err(ImageError::Malformed("anti_windup is neither 0 nor 1")),
            };
            let gains = DorsalOnlyGains {
                lambda: [f[8], f[9], f[10]],
                k1: f[11],
                k2: f[12],
                switching,
                anti_windup,
                min_b_star_fraction: f[14],
            };
            check_dorsal_gains(&gains)?;
            let c_tilde = [f[0], f[1], f[2], f[3]];
            let b = [f[4], f[5], f[6], f[7]];
            if !c_tilde.iter().chain(&b).all(|v| v.is_finite()) {
                return Err(ImageError::InvalidValue("C~ or b is not finite"));
            }
            Ok(LawImage::DorsalOnly { c_tilde, b, gains })
        }
        other => Err(ImageError::UnknownLaw(other)),
    }
}

/// The checks of the `diveplane` crate's `DorsalOnlyController::new`, repeated on the vehicle.
fn check_dorsal_gains(g: &DorsalOnlyGains) -> Result<(), ImageError> {
    let [l0, l1, l2] = g.lambda;
    if !(l0 > 0.0 && l1 > 0.0 && l2 > 0.0 && l2 * l1 > l0 && g.lambda.iter().all(|v| v.is_finite())) {
        return Err(ImageError::InvalidValue("lambda: Pi(s) of Eq. (54) must be Hurwitz"));
    }
    if !(g.k1 >= 0.0 && g.k1.is_finite() && g.k2 >= 0.0 && g.k2.is_finite()) {
        return Err(ImageError::InvalidValue("k1 and k2 must be finite and non-negative"));
    }
    if let Switching::Saturation { epsilon } = g.switching {
        if !(epsilon > 0.0 && epsilon.is_finite()) {
            return Err(ImageError::InvalidValue("epsilon must be positive and finite"));
        }
    }
    if !(g.min_b_star_fraction >= 0.0 && g.min_b_star_fraction < 1.0) {
        return Err(ImageError::InvalidValue("min_b_star_fraction must be in [0, 1)"));
    }
    Ok(())
}

fn read_estimator(r: &mut Reader) -> Result<EstimatorImage, ImageError> {
    let tag = r.u32()?;
    let len = r.u32()? as usize;
    match tag {
        ESTIMATOR_TRUE_STATE => Err(ImageError::TrueStateOnVehicle),
        ESTIMATOR_EKF => {
            if len != EKF_BODY_LEN {
                return Err(ImageError::Malformed("the EKF's body is not 104 bytes"));
            }
            Ok(EstimatorImage::Ekf(read_ekf(r)?))
        }
        ESTIMATOR_WAVE_FILTER => {
            if len != WAVE_BODY_LEN {
                return Err(ImageError::Malformed("the wave filter's body is not 128 bytes"));
            }
            let ekf = read_ekf(r)?;
            let s = WaveFilterSettings {
                ekf,
                wave_peak_frequency_rad_s: r.f64()?,
                wave_damping: r.f64()?,
                wave_std_m: r.f64()?,
            };
            s.validate().map_err(ImageError::Settings)?;
            Ok(EstimatorImage::WaveFilter(s))
        }
        other => Err(ImageError::UnknownEstimator(other)),
    }
}

mod error;
mod wire;

pub use error::ImageError;

pub use wire::crc32;
use wire::{le_u32, Reader, Writer};

#[cfg(test)]
mod tests;
