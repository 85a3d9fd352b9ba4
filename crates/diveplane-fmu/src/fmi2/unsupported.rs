//! The FMI 2.0 functions this co-simulation FMU does not provide (FMU state get/set and
//! serialisation, directional and input/output derivatives): each logs that it is not
//! supported and returns `fmi2Error`; the model description declares none of them.

use super::*;

/// `fmi2GetFMUstate` (not supported).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, _state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe { unsupported(c, "fmi2GetFMUstate") }
}

/// `fmi2SetFMUstate` (not supported).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, _state: fmi2FMUstate) -> fmi2Status {
    unsafe { unsupported(c, "fmi2SetFMUstate") }
}

/// `fmi2FreeFMUstate` (not supported).
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, _state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe { unsupported(c, "fmi2FreeFMUstate") }
}

/// `fmi2SerializedFMUstateSize` (not supported).
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    _state: fmi2FMUstate,
    _size: *mut usize,
) -> fmi2Status {
    unsafe { unsupported(c, "fmi2SerializedFMUstateSize") }
}

/// `fmi2SerializeFMUstate` (not supported).
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    _state: fmi2FMUstate,
    _bytes: *mut fmi2Byte,
    _size: usize,
) -> fmi2Status {
    unsafe { unsupported(c, "fmi2SerializeFMUstate") }
}

/// `fmi2DeSerializeFMUstate` (not supported).
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    _bytes: *const fmi2Byte,
    _size: usize,
    _state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe { unsupported(c, "fmi2DeSerializeFMUstate") }
}

/// `fmi2GetDirectionalDerivative` (not supported).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vUnknown: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    unsafe { unsupported(c, "fmi2GetDirectionalDerivative") }
}

/// `fmi2SetRealInputDerivatives` (not supported: inputs are held over a step).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    unsafe { unsupported(c, "fmi2SetRealInputDerivatives") }
}

/// `fmi2GetRealOutputDerivatives` (not supported).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    unsafe { unsupported(c, "fmi2GetRealOutputDerivatives") }
}
