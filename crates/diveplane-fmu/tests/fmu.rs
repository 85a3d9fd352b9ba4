//! The FMUs through their FMI 2.0 C functions (called from Rust, as an importer calls them
//! after `dlopen`): the plant of Eq. (1)/(5)-(6) at rest stays at rest, the plant under a
//! held camber command matches the simulator's own closed loop (the same RK4 at the same
//! step) to 1e-12, and bad input (a wrong GUID, missing resources, null pointers, a step
//! past the scenario, a scenario the FMU cannot represent) is an `fmi2Error` or a null
//! instance with a one-line reason through the logger, never a crash.

use diveplane::control::{DepthCommand, DepthInput, DepthLaw, HeldFoils, LawError};
use diveplane::scenario::Scenario;
use diveplane::sim::{ClosedLoop, PitchSetpoint, Rk4, Sampling};
use diveplane_fmu::fmi2::*;
use diveplane_fmu::resources::{self, Role};
use diveplane_fmu::{plant, Model};
use std::ffi::{c_char, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The messages the logger received, per test (each test passes its own as the environment).
type Log = Mutex<Vec<(fmi2Status, String)>>;

/// The logger, non-variadic: FMUs call it with "%s" and one string, and on x86-64 SysV a
/// variadic call with six integer-class arguments passes them as a plain call does.
unsafe extern "C" fn logger(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    status: fmi2Status,
    _category: fmi2String,
    format: fmi2String,
    text: *const c_char,
) {
    let log = unsafe { &*(env as *const Log) };
    let format = unsafe { CStr::from_ptr(format) }.to_string_lossy().into_owned();
    assert_eq!(format, "%s", "messages go through %s");
    let text = unsafe { CStr::from_ptr(text) }.to_string_lossy().into_owned();
    log.lock().unwrap().push((status, text));
}

fn callbacks(log: &Log) -> fmi2CallbackFunctions {
    type Plain =
        unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, *const c_char);
    let plain: Plain = logger;
    fmi2CallbackFunctions {
        // SAFETY: see `logger`.
        logger: Some(unsafe { std::mem::transmute::<Plain, fmi2CallbackLogger>(plain) }),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut c_void,
    }
}

/// The resources of `scenario` in a temporary folder, and their GUID.
fn unpack(scenario: &Path, role: Role) -> (tempfile::TempDir, String) {
    let files = resources::bundle(scenario, role).unwrap();
    let dir = tempfile::tempdir().unwrap();
    resources::write_dir(&dir.path().join("resources"), &files).unwrap();
    (dir, resources::guid(&files))
}

fn uri(dir: &Path) -> CString {
    CString::new(format!("file://{}/resources", dir.display())).unwrap()
}

fn instantiate(dir: &Path, guid: &str, cb: &fmi2CallbackFunctions) -> fmi2Component {
    let guid = CString::new(guid).unwrap();
    unsafe { fmi2Instantiate(c"test".as_ptr(), fmi2CoSimulation, guid.as_ptr(), uri(dir).as_ptr(), cb, 0, 0) }
}

fn initialise(c: fmi2Component, stop: f64) {
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, stop), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
    }
}

fn get(c: fmi2Component, vrs: &[u32]) -> Vec<f64> {
    let mut out = vec![0.0; vrs.len()];
    assert_eq!(unsafe { fmi2GetReal(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }, fmi2OK);
    out
}

const STATE: [u32; 4] = [plant::vr::Z, plant::vr::W, plant::vr::Q, plant::vr::THETA];

#[test]
fn the_plant_at_rest_with_no_camber_and_calm_water_stays_at_rest() {
    // The paper's vehicle (x_GB = 0, no foils in this scenario): level flight at rest is an
    // equilibrium of Eq. (5)-(6) with delta = 0, to the bit.
    let log = Log::default();
    let cb = callbacks(&log);
    let (dir, guid) = unpack(&root().join("scenarios/paper/fig3_nominal.toml"), Role::Plant);
    let c = instantiate(dir.path(), &guid, &cb);
    assert!(!c.is_null(), "{:?}", log.lock().unwrap());
    initialise(c, 2.0);
    for k in 0..100 {
        assert_eq!(unsafe { fmi2DoStep(c, k as f64 * 0.02, 0.02, 1) }, fmi2OK, "{:?}", log.lock().unwrap());
    }
    assert_eq!(get(c, &STATE), vec![0.0; 4]);
    assert_eq!(get(c, &[plant::vr::DELTA, plant::vr::F_D, plant::vr::F_P]), vec![0.0; 3]);
    unsafe { fmi2FreeInstance(c) };
    assert!(log.lock().unwrap().is_empty());
}

/// A law that asks for a fixed camber: the simulator's loop with it is the plant under a held
/// command.
#[derive(Clone)]
struct Held(f64);
impl DepthLaw for Held {
    fn name(&self) -> &'static str {
        "held"
    }
    fn command(&self, _: &DepthInput, _: &mut [f64]) -> Result<DepthCommand, LawError> {
        Ok(DepthCommand::new(self.0, 0.0))
    }
}

#[test]
fn the_plant_matches_the_simulators_loop_under_a_held_command() {
    // fig6_waves: the physical vehicle's lagged, rate-limited actuator, its foils at St* and
    // the Section C wave (relative-velocity formulation). A command past the rate limit, then
    // past the magnitude limit, held over each communication step: the FMU's RK4 at 1 ms
    // against the simulator's loop with the same command (the same RK4, the same step).
    let path = root().join("scenarios/physical/fig6_waves.toml");
    let s = Scenario::load(&path).unwrap();
    let log = Log::default();
    let cb = callbacks(&log);
    let (dir, guid) = unpack(&path, Role::Plant);
    let c = instantiate(dir.path(), &guid, &cb);
    assert!(!c.is_null(), "{:?}", log.lock().unwrap());
    initialise(c, 4.0);
    let h = 0.02;
    let mut fmu = Vec::new();
    for (k, command) in [(0, 0.01), (50, 0.08)] {
        let vr = [plant::vr::CAMBER_CMD];
        assert_eq!(unsafe { fmi2SetReal(c, vr.as_ptr(), 1, [command].as_ptr()) }, fmi2OK);
        for j in 0..50 {
            let t = (k + j) as f64 * h;
            assert_eq!(unsafe { fmi2DoStep(c, t, h, 1) }, fmi2OK, "{:?}", log.lock().unwrap());
            fmu.push(get(c, &[STATE[0], STATE[1], STATE[2], STATE[3], plant::vr::DELTA]));
        }
    }
    unsafe { fmi2FreeInstance(c) };

    // The simulator's loop under the first part's command, over the first part.
    let l = &s.closed_loop;
    let foils = l.foils().unwrap().clone();
    let sim = ClosedLoop::new(l.plant().clone(), Held(0.01), *l.command())
        .unwrap()
        .with_camber_actuator(*l.camber_actuator())
        .unwrap()
        .with_disturbance(l.disturbance().clone())
        .with_foils(foils, HeldFoils, PitchSetpoint::default());
    let run = sim.run(Rk4::new(1e-3), s.initial, Sampling { t_end: 1.0, dt: h });
    assert!(run.outcome.is_ok());
    let mut worst = 0.0f64;
    for (k, sample) in run.samples.iter().skip(1).enumerate() {
        let want = [sample.z, sample.w, sample.q, sample.theta, sample.delta];
        for (a, b) in fmu[k].iter().zip(want) {
            worst = worst.max((a - b).abs());
        }
    }
    assert!(worst < 1e-12, "largest difference {worst:e}");
    assert!(fmu[49][0].abs() > 1e-3, "the command moved the vehicle: {:?}", fmu[49]);
    // The command of the second part is past the 0.04 m limit: the applied camber stops there.
    let last = fmu.last().unwrap();
    assert!((last[4] - 0.04).abs() < 1e-3 && last[4] <= 0.04, "{last:?}");
}

#[test]
fn a_wrong_guid_or_missing_resources_is_a_null_instance_with_the_reason_logged() {
    let log = Log::default();
    let cb = callbacks(&log);
    let (dir, guid) = unpack(&root().join("scenarios/paper/fig3_nominal.toml"), Role::Plant);
    let c = instantiate(dir.path(), "00000000-0000-0000-0000-000000000000", &cb);
    assert!(c.is_null());
    let last = log.lock().unwrap().pop().unwrap();
    assert_eq!(last.0, fmi2Error);
    assert!(last.1.contains("fmuGUID") && last.1.contains(&guid), "{}", last.1);

    let empty = tempfile::tempdir().unwrap();
    assert!(instantiate(empty.path(), &guid, &cb).is_null());
    let last = log.lock().unwrap().pop().unwrap();
    assert!(last.1.contains("resources folder"), "{}", last.1);
    assert!(!last.1.contains('\n'));

    // A changed resource no longer has the GUID.
    std::fs::write(dir.path().join("resources/scenario.toml"), "name = 1\n").unwrap();
    assert!(instantiate(dir.path(), &guid, &cb).is_null());
    assert!(log.lock().unwrap().pop().unwrap().1.contains("fmuGUID"));

    // Model exchange is refused; null arguments too, without a crash.
    let guid_c = CString::new(guid).unwrap();
    let c = unsafe { fmi2Instantiate(c"x".as_ptr(), 0, guid_c.as_ptr(), uri(dir.path()).as_ptr(), &cb, 0, 0) };
    assert!(c.is_null());
    assert!(log.lock().unwrap().pop().unwrap().1.contains("co-simulation only"));
    let c = unsafe { fmi2Instantiate(c"x".as_ptr(), 1, guid_c.as_ptr(), std::ptr::null(), &cb, 0, 0) };
    assert!(c.is_null());
    assert!(log.lock().unwrap().pop().unwrap().1.contains("fmuResourceLocation is null"));
    let c = unsafe { fmi2Instantiate(c"x".as_ptr(), 1, guid_c.as_ptr(), c"http://x".as_ptr(), &cb, 0, 0) };
    assert!(c.is_null());
    assert!(log.lock().unwrap().pop().unwrap().1.contains("not a file: URI"));
    assert!(
        unsafe { fmi2Instantiate(c"x".as_ptr(), 1, guid_c.as_ptr(), c"x".as_ptr(), std::ptr::null(), 0, 0) }.is_null()
    );
}

#[test]
fn null_pointers_bad_references_and_steps_past_the_scenario_are_errors() {
    let log = Log::default();
    let cb = callbacks(&log);
    let null = std::ptr::null_mut();
    unsafe {
        assert_eq!(fmi2DoStep(null, 0.0, 0.1, 1), fmi2Error);
        assert_eq!(fmi2GetReal(null, [10u32].as_ptr(), 1, [0.0].as_mut_ptr()), fmi2Error);
        assert_eq!(fmi2Terminate(null), fmi2Error);
        fmi2FreeInstance(null);
    }
    let (dir, guid) = unpack(&root().join("scenarios/paper/fig3_nominal.toml"), Role::Plant);
    let c = instantiate(dir.path(), &guid, &cb);
    assert!(!c.is_null());
    let last = |log: &Log| log.lock().unwrap().pop().map(|m| m.1).unwrap_or_default();
    unsafe {
        // Stepping before initialisation.
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), fmi2Error);
        assert!(last(&log).contains("not initialized"));
        // The scenario lasts 40 s.
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 100.0), fmi2Error);
        assert!(last(&log).contains("simulation.duration_s"));
        initialise(c, 40.0);
        assert_eq!(fmi2GetReal(c, std::ptr::null(), 1, [0.0].as_mut_ptr()), fmi2Error);
        assert!(last(&log).contains("vr is null"));
        assert_eq!(fmi2GetReal(c, [10u32].as_ptr(), 1, std::ptr::null_mut()), fmi2Error);
        assert!(last(&log).contains("value is null"));
        assert_eq!(fmi2GetReal(c, [999u32].as_ptr(), 1, [0.0].as_mut_ptr()), fmi2Error);
        assert!(last(&log).contains("999"));
        assert_eq!(fmi2SetReal(c, [10u32].as_ptr(), 1, [0.0].as_ptr()), fmi2Error);
        assert!(last(&log).contains("not an input"));
        assert_eq!(fmi2SetReal(c, [0u32].as_ptr(), 1, [f64::NAN].as_ptr()), fmi2Error);
        assert!(last(&log).contains("not finite"));
        assert_eq!(fmi2GetInteger(c, [0u32].as_ptr(), 1, [0].as_mut_ptr()), fmi2Error);
        assert_eq!(fmi2GetFMUstate(c, std::ptr::null_mut()), fmi2Error);
        assert!(last(&log).contains("not supported"));
        assert_eq!(fmi2DoStep(c, 1.0, 0.1, 1), fmi2Error);
        assert!(last(&log).contains("is not the FMU's time"));
        assert_eq!(fmi2DoStep(c, 0.0, -0.1, 1), fmi2Error);
        assert!(last(&log).contains("positive"));
        assert_eq!(fmi2DoStep(c, 0.0, 39.0, 1), fmi2OK);
        assert_eq!(fmi2DoStep(c, 39.0, 2.0, 1), fmi2Error);
        assert!(last(&log).contains("simulation.duration_s = 40"));
        // Still usable: the refused step changed nothing.
        assert_eq!(fmi2DoStep(c, 39.0, 1.0, 1), fmi2OK);
        let mut t = 0.0;
        assert_eq!(fmi2GetRealStatus(c, 2, &mut t), fmi2OK);
        assert_eq!(t, 40.0);
        assert_eq!(fmi2Reset(c), fmi2OK);
        assert_eq!(fmi2GetRealStatus(c, 2, &mut t), fmi2OK);
        assert_eq!(t, 0.0);
        fmi2FreeInstance(c);
    }
    for (_, message) in log.lock().unwrap().iter() {
        assert!(!message.contains('\n'), "{message}");
    }
}

fn build(path: &str, role: Role, set: &[(&str, &str)]) -> Result<Model, String> {
    let set: Vec<(String, String)> = set.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    let s = Scenario::load_with_overrides(&root().join(path), &set).unwrap();
    Model::build(role, &s)
}

#[test]
fn scenarios_the_fmus_cannot_represent_are_refused_naming_the_field() {
    let err = |path, role, set: &[(&str, &str)]| build(path, role, set).unwrap_err();
    // fig6_waves with an adaptive integrator, beside a copy of its vehicle path made absolute.
    let text = std::fs::read_to_string(root().join("scenarios/physical/fig6_waves.toml")).unwrap();
    let vehicle = root().join("vehicles/physical.toml");
    let text = text
        .replace(
            "vehicle = \"../../vehicles/physical.toml\"",
            &format!("vehicle = {:?}", vehicle.display().to_string()),
        )
        .replace("integrator = \"rk4\"", "integrator = \"dopri5\"")
        .replace("step_s = 0.001", "");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("adaptive.toml"), text).unwrap();
    let s = Scenario::load(&dir.path().join("adaptive.toml")).unwrap();
    let e = Model::build(Role::Plant, &s).unwrap_err();
    assert!(e.starts_with("simulation.integrator:"), "{e}");
    let e = err("scenarios/physical/fig6_waves.toml", Role::Controller, &[]);
    assert!(e.starts_with("vehicle_computer:"), "{e}");
    let e = err("scenarios/vehicle_computer/eq13.toml", Role::Controller, &[]);
    assert!(e.starts_with("vehicle_computer.sensors:"), "{e}");
    let ideal = [("vehicle_computer.sensors", "\"ideal\""), ("vehicle_computer.estimator", "\"true_state\"")];
    let e = err("scenarios/vehicle_computer/eq13.toml", Role::Controller, &ideal);
    assert!(e.starts_with("command.governor:"), "{e}");
    let mut delayed = ideal.to_vec();
    delayed.push(("vehicle_computer.delay_samples", "1"));
    let e = err("scenarios/vehicle_computer/eq13.toml", Role::Controller, &delayed);
    assert!(e.starts_with("vehicle_computer.delay_samples = 1:"), "{e}");
    let mut pitch = ideal.to_vec();
    pitch.push(("vehicle_computer.period_s", "0.02"));
    pitch.push(("command.governor.enabled", "false"));
    let e = err("scenarios/physical/pitch_setpoint.toml", Role::Controller, &pitch);
    assert!(e.starts_with("controller.pitch.law = \"adaptive_predictive\":"), "{e}");
    assert!(!e.contains('\n'));
    // What they do represent.
    assert!(build("crates/diveplane-fmu/tests_py/closed_loop.toml", Role::Controller, &[]).is_ok());
    assert!(build("scenarios/vehicle_computer/eq13.toml", Role::Plant, &[]).is_ok());
}

#[test]
fn the_controller_holds_its_period_and_starts_from_the_scenario() {
    let m = build("crates/diveplane-fmu/tests_py/closed_loop.toml", Role::Controller, &[]).unwrap();
    let Model::Controller(mut c) = m else { panic!("a controller") };
    assert_eq!(c.period(), 0.02);
    assert!(c.do_step(0.0, 0.01).unwrap_err().contains("vehicle_computer.period_s = 0.02"));
    c.do_step(0.0, 0.02).unwrap();
    // At rest on the reference: the first command is the law's at rest (finite, no fault).
    let cmd = c.get(diveplane_fmu::controller::vr::CAMBER_CMD).unwrap();
    assert!(cmd.is_finite());
    assert_eq!(c.get(diveplane_fmu::controller::vr::FAULT).unwrap(), 0.0);
}

#[test]
fn the_same_scenario_gives_the_same_guid_and_description() {
    let path = root().join("scenarios/physical/fig6_waves.toml");
    let a = resources::bundle(&path, Role::Plant).unwrap();
    let b = resources::bundle(&path, Role::Plant).unwrap();
    assert_eq!(resources::guid(&a), resources::guid(&b));
    let c = resources::bundle(&path, Role::Controller).unwrap();
    assert_ne!(resources::guid(&a), resources::guid(&c), "the role is part of the content");
    let s = Scenario::load(&path).unwrap();
    let m = Model::build(Role::Plant, &s).unwrap();
    let x = diveplane_fmu::model_description(Role::Plant, &m, "n", "a <b> & \"c\"", &resources::guid(&a), 0.01);
    assert!(x.contains("description=\"a &lt;b&gt; &amp; &quot;c&quot;\""));
    assert!(x.contains("stopTime=\"40.0\""));
    assert!(x.contains("<Real unit=\"1\" start=\"0.107\"/>"), "the Strouhal inputs start at St*");
}

#[test]
fn a_plant_that_diverges_says_why_and_refuses_to_go_on() {
    // A camber command no fin gives, on the paper's ideal actuator: the pitch runs away.
    let log = Log::default();
    let cb = callbacks(&log);
    let (dir, guid) = unpack(&root().join("scenarios/paper/fig3_nominal.toml"), Role::Plant);
    let c = instantiate(dir.path(), &guid, &cb);
    initialise(c, 40.0);
    let vr = [plant::vr::CAMBER_CMD];
    assert_eq!(unsafe { fmi2SetReal(c, vr.as_ptr(), 1, [5.0].as_ptr()) }, fmi2OK);
    let failed = (0..400).position(|k| unsafe { fmi2DoStep(c, k as f64 * 0.1, 0.1, 1) } != fmi2OK);
    let k = failed.expect("diverges within 40 s");
    let message = log.lock().unwrap().pop().unwrap().1;
    assert!(message.contains("diverged") && message.contains("theta_max"), "{message}");
    assert_eq!(unsafe { fmi2DoStep(c, k as f64 * 0.1, 0.1, 1) }, fmi2Error);
    assert!(log.lock().unwrap().pop().unwrap().1.contains("stopped earlier"));
    // The state it reached can still be read.
    assert!(get(c, &STATE).iter().all(|v| v.is_finite()));
    unsafe { fmi2FreeInstance(c) };
}
