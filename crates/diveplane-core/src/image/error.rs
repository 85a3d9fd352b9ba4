//! Why an autopilot image was not written or not read: each refusal names the field and
//! the value, so a vehicle computer can report it without `std`.

use super::*;

/// Why an image was not written or not read.
#[derive(Clone, Debug, PartialEq)]
pub enum ImageError {
    /// The output buffer is shorter than the image.
    BufferTooSmall {
        /// Bytes the image needs.
        needed: usize,
    },
    /// The input ends before the header, or before the length the header gives.
    Truncated {
        /// Bytes the header promises (or the header's own length).
        needed: usize,
        /// Bytes given.
        got: usize,
    },
    /// The first four bytes are not [`MAGIC`].
    BadMagic,
    /// A format version this code does not read.
    UnsupportedVersion(u32),
    /// The CRC-32 stored at the end does not match the bytes before it.
    ChecksumMismatch {
        /// The stored value.
        stored: u32,
        /// The value of the bytes.
        computed: u32,
    },
    /// A law tag this code does not know.
    UnknownLaw(u32),
    /// An estimator tag this code does not know.
    UnknownEstimator(u32),
    /// The true-state estimator, which exists only in simulation.
    TrueStateOnVehicle,
    /// The bytes do not follow the layout (a section's length, a reserved field, a flag).
    Malformed(&'static str),
    /// A plant coefficient, gain or setting that the autopilot cannot run with.
    InvalidValue(&'static str),
    /// The breadth stations are refused.
    Profile(ProfileError),
    /// The estimator's settings are refused.
    Settings(SettingsError),
    /// The period or camber limit is refused.
    Autopilot(AutopilotError),
}

impl fmt::Display for ImageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BufferTooSmall { needed } => write!(f, "the buffer is shorter than the image's {needed} bytes"),
            Self::Truncated { needed, got } => write!(f, "the image is truncated: {got} bytes of {needed}"),
            Self::BadMagic => f.write_str("not an autopilot image (bad magic)"),
            Self::UnsupportedVersion(v) => {
                write!(f, "image format version {v}; this autopilot reads version {FORMAT_VERSION}")
            }
            Self::ChecksumMismatch { stored, computed } => {
                write!(f, "image checksum mismatch: stored {stored:#010x}, computed {computed:#010x}")
            }
            Self::UnknownLaw(t) => write!(f, "unknown law tag {t}"),
            Self::UnknownEstimator(t) => write!(f, "unknown estimator tag {t}"),
            Self::TrueStateOnVehicle => f.write_str("the true-state estimator runs only in simulation"),
            Self::Malformed(what) => write!(f, "malformed image: {what}"),
            Self::InvalidValue(what) => write!(f, "invalid value in image: {what}"),
            Self::Profile(e) => write!(f, "breadth profile: {e}"),
            Self::Settings(e) => write!(f, "{e}"),
            Self::Autopilot(e) => write!(f, "{e}"),
        }
    }
}

impl core::error::Error for ImageError {}
