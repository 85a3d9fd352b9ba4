//! The exact Lie derivatives of Eq. (49)-(50) (crossflow and restoring included) against
//! central finite differences of the lower-order terms along f and b, and the closed-form
//! terms against the nested dual numbers through the full nonlinear model.

mod common;

use diveplane::analysis::analyze;
use diveplane::control::{DorsalOnlyController, DorsalOnlyGains, LieTerms};
use diveplane::vehicle::{VehicleModel, VehicleParams};
use proptest::prelude::*;

fn controller() -> (DorsalOnlyController, VehicleModel) {
    controller_for(&common::paper_vehicle())
}

fn controller_for(vehicle: &std::path::Path) -> (DorsalOnlyController, VehicleModel) {
    let p = VehicleParams::load(vehicle).unwrap();
    let model = VehicleModel::new(&p);
    let a = analyze(&model).unwrap();
    (DorsalOnlyController::new(model.clone(), &a, DorsalOnlyGains::default()).unwrap(), model)
}

fn along(x: [f64; 4], v: [f64; 4], h: f64) -> [f64; 4] {
    std::array::from_fn(|i| x[i] + h * v[i])
}

fn close(exact: f64, fd: f64, scale: f64) -> bool {
    (exact - fd).abs() <= 1e-6 * scale.max(exact.abs())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn lie_terms_match_finite_differences(
        z in -2.0..5.0f64, w in -0.3..0.3f64, q in -0.3..0.3f64, theta in -0.5..0.5f64,
    ) {
        let (c, model) = controller();
        let x = [z, w, q, theta];
        let lie = c.lie_terms(x);
        let f = model.drift(x);
        let b: [f64; 4] = model.camber_column().into();
        let h = 1e-6;
        let d = |g: &dyn Fn([f64; 4]) -> f64, v: [f64; 4]| (g(along(x, v, h)) - g(along(x, v, -h))) / (2.0 * h);
        let xi1 = |y: [f64; 4]| c.output(&y);
        let xi2 = |y: [f64; 4]| c.xi2(y);
        let xi3 = |y: [f64; 4]| c.lie_terms(y).xi[2];
        prop_assert!(close(lie.xi[1], d(&xi1, f), 1e-3));
        prop_assert!(close(lie.xi[2], d(&xi2, f), 1e-2));
        prop_assert!(close(lie.a_star, d(&xi3, f), 1e-1), "a* {} vs {}", lie.a_star, d(&xi3, f));
        prop_assert!(close(lie.b_star, d(&xi3, b), 1e-1), "b* {} vs {}", lie.b_star, d(&xi3, b));
        prop_assert!(close(lie.psi_u, d(&xi2, b), 1e-3), "psi_u {} vs {}", lie.psi_u, d(&xi2, b));
    }
}

#[test]
fn b_star_at_rest_is_the_linear_value_minus_mu1_kp() {
    let (c, model) = controller();
    let a = analyze(&model).unwrap();
    let lie = c.lie_terms([0.0; 4]);
    assert!((lie.b_star + a.mu1 * a.k_p).abs() < 1e-9 * (a.mu1 * a.k_p).abs());
    assert!(lie.psi_u.abs() < 1e-12, "C~ A b = 0, so psi_u(0) = 0");
}

/// The paper vehicle with a tapered four-station breadth table instead of the constant breadth.
fn station_controller() -> (DorsalOnlyController, VehicleModel) {
    let dir = common::tempdir();
    let table = common::edited(
        &common::paper_vehicle(),
        &[(
            "breadth = { value = 0.0956,",
            "stations = { x = [-0.641, -0.3, 0.2, 0.641], b = [0.02, 0.0956, 0.0956, 0.05], unit = \"m\", source = \"inferred\" }\n# breadth = { value = 0.0956,",
        )],
        dir.path(),
        "stations.toml",
    );
    let out = controller_for(&table);
    assert_eq!(out.1.profile().stations().len(), 4, "the station table is in use");
    out
}

/// `[xi1, xi2, xi3, a*, b*, psi_u]`.
fn terms(l: &LieTerms) -> [f64; 6] {
    [l.xi[0], l.xi[1], l.xi[2], l.a_star, l.b_star, l.psi_u]
}

const NAMES: [&str; 6] = ["xi1", "xi2", "xi3", "a*", "b*", "psi_u"];

/// The largest |term| (dual numbers) over the corners and centre of the tested box
/// (|w|, |q|, |theta| <= 0.5): each term's natural magnitude.
fn magnitudes(c: &DorsalOnlyController) -> [f64; 6] {
    let mut out = [0.0f64; 6];
    for w in [-0.5, 0.0, 0.5] {
        for q in [-0.5, 0.0, 0.5] {
            for theta in [-0.5, 0.0, 0.5] {
                let t = terms(&c.lie_terms_dual([1.0, w, q, theta]));
                for (o, v) in out.iter_mut().zip(t) {
                    *o = o.max(v.abs());
                }
            }
        }
    }
    out
}

/// `|a - b| / max(|a|, |b|, floor)`.
fn rel(a: f64, b: f64, floor: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(floor).max(f64::MIN_POSITIVE)
}

/// The closed-form terms against the dual-number reference, to 1e-12 relative. Every term
/// crosses zero somewhere in the state box, where two evaluation orders can only agree in
/// absolute terms (round-off of the summands, about 1e-16 of the term's magnitude); so the
/// denominator is floored at 1e-3 of the term's magnitude over the box. psi_u(0) = 0 exactly.
fn check_closed_form(c: &DorsalOnlyController, mag: &[f64; 6], x: [f64; 4]) -> Result<(), TestCaseError> {
    let cf = terms(&c.lie_terms(x));
    let du = terms(&c.lie_terms_dual(x));
    for k in 0..6 {
        let (a, b) = (cf[k], du[k]);
        let r = rel(a, b, 1e-3 * mag[k]);
        prop_assert!(r <= 1e-12, "{} at {x:?}: closed form {a:e} vs dual {b:e} (rel {r:e})", NAMES[k]);
    }
    Ok(())
}

/// States whose split point w/q falls inside a segment of each profile (x in (-0.641, 0.641)).
fn split_states() -> Vec<[f64; 4]> {
    let mut out = Vec::new();
    for &r in &[-0.6, -0.45, -0.3, -0.1, 0.0, 0.15, 0.2, 0.35, 0.6] {
        for &q in &[0.4, -0.25, 0.05] {
            out.push([0.7, r * q, q, 0.1]);
        }
    }
    out
}

/// The paper vehicle and the station-table vehicle, each with its term magnitudes.
static CONTROLLERS: std::sync::LazyLock<[(DorsalOnlyController, [f64; 6]); 2]> = std::sync::LazyLock::new(|| {
    [controller().0, station_controller().0].map(|c| {
        let mag = magnitudes(&c);
        (c, mag)
    })
});

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]
    #[test]
    fn closed_form_lie_terms_match_dual_numbers(
        z in -2.0..5.0f64, w in -0.5..0.5f64, q in -0.5..0.5f64, theta in -0.5..0.5f64,
        r in -0.64..0.64f64, q_zero in proptest::bool::ANY,
    ) {
        let q = if q_zero { 0.0 } else { q };
        for (c, mag) in CONTROLLERS.iter() {
            check_closed_form(c, mag, [z, w, q, theta])?;
            // The same pitch rate with the split point w/q at r, inside the body.
            check_closed_form(c, mag, [z, r * q, q, theta])?;
        }
    }
}

#[test]
fn closed_form_lie_terms_match_dual_numbers_at_special_points() {
    let mut states = split_states();
    states.extend([[0.0; 4], [1.0, 0.3, 0.0, 0.2], [1.0, -0.3, 0.0, -0.4], [0.0, 0.0, 0.3, 0.0]]);
    for (c, mag) in CONTROLLERS.iter() {
        for &x in &states {
            check_closed_form(c, mag, x).unwrap();
        }
    }
}

/// The law's switching functions mark its corners: the first two are S + epsilon and
/// S - epsilon, with S the law's own sliding variable; the other two vanish where the
/// crossflow's split point w/q reaches the hull's ends, and there (only) a* has a kink in w:
/// its one-sided slopes differ.
#[test]
fn the_switching_functions_vanish_on_the_laws_corners() {
    use diveplane::control::{DepthInput, DepthLaw, FoilForcing, MAX_SWITCHING};
    let (c, _) = controller();
    let input = |x: [f64; 4]| DepthInput {
        t: 0.0,
        x,
        aux: &[0.01],
        reference: [0.5, 0.1, 0.0, 0.0],
        foil: FoilForcing::default(),
        camber_max: f64::INFINITY,
        sin_cos_theta: None,
    };
    let x = [0.4, 0.02, 0.05, 0.01]; // z m, w m/s, q rad/s, theta rad
    let mut g = [0.0; MAX_SWITCHING];
    assert_eq!(c.switching(&input(x), &mut g), 4);
    let s = c.command(&input(x), &mut [0.0]).unwrap().diagnostics[0];
    let eps = 0.01; // DorsalOnlyGains::default()
    assert_eq!((g[0], g[1]), (s + eps, s - eps));
    let stations = c.model().profile().stations().to_vec();
    let nose = stations[stations.len() - 1].0;
    let q = 0.05;
    let on_nose = [0.4, nose * q, q, 0.01];
    c.switching(&input(on_nose), &mut g);
    assert!(g[3].abs() < 1e-15, "{g:?}");
    let a_star = |w: f64| c.lie_terms([0.4, w, q, 0.01]).a_star;
    let kink = |w: f64| {
        let h = 1e-6;
        let (left, right) = ((a_star(w) - a_star(w - h)) / h, (a_star(w + h) - a_star(w)) / h);
        (right - left).abs()
    };
    assert!(kink(nose * q) > 100.0 * kink(0.5 * nose * q), "{} {}", kink(nose * q), kink(0.5 * nose * q));
}

/// The law's inputs at the states `xs`, with varied integrals and references.
fn inputs(xs: &[[f64; 4]]) -> Vec<diveplane::control::DepthInput<'static>> {
    const AUX: [f64; 3] = [0.0, -0.7, 2.5];
    xs.iter()
        .enumerate()
        .map(|(i, &x)| diveplane::control::DepthInput {
            t: i as f64,
            x,
            aux: std::slice::from_ref(&AUX[i % 3]),
            reference: [1.0, 0.1 * i as f64, -0.02, 0.003 * i as f64],
            foil: Default::default(),
            camber_max: f64::INFINITY,
            // Half of them leave sin and cos to the law.
            sin_cos_theta: (i % 2 == 0).then(|| x[3].sin_cos()),
        })
        .collect()
}

/// `commands` against `command` one input at a time: the same bits in every field, and
/// the first failure's index and error.
fn check_batch(c: &DorsalOnlyController, xs: &[[f64; 4]]) -> Result<(), TestCaseError> {
    use diveplane::control::{DepthCommand, DepthLaw};
    let inputs = inputs(xs);
    let mut batch = vec![DepthCommand::new(f64::NAN, f64::NAN); xs.len()];
    let batched = c.commands(&inputs, &mut batch);
    let alone: Vec<_> = inputs.iter().map(|input| c.command(input, &mut [0.0])).collect();
    let first_failure = alone.iter().position(|r| r.is_err());
    match (batched, first_failure) {
        (Ok(()), None) => {}
        (Err((k, e)), Some(f)) => {
            prop_assert_eq!(k, f);
            prop_assert_eq!(Err(e), alone[f]);
        }
        (b, f) => prop_assert!(false, "batched {:?}, alone first fails at {:?}", b, f),
    }
    let bits = |d: &DepthCommand| {
        let m = d.breadth_moments.unwrap_or([f64::NAN; 4]);
        [d.delta, d.output, d.diagnostics[0], d.diagnostics[1], d.diagnostics[2], m[0], m[1], m[2], m[3]]
            .map(f64::to_bits)
    };
    for (got, want) in batch.iter().zip(&alone).take(first_failure.unwrap_or(xs.len())) {
        prop_assert_eq!(bits(got), bits(want.as_ref().unwrap()));
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(100))]
    /// The batched law (Eq. 56 in F64x4 lanes, four inputs per pass) that output samples use.
    #[test]
    fn batched_commands_have_the_bits_of_one_at_a_time(
        xs in prop::collection::vec(
            (-2.0..5.0f64, -0.3..0.3f64, -0.3..0.3f64, -0.5..0.5f64).prop_map(|(z, w, q, t)| [z, w, q, t]),
            1..11,
        ),
    ) {
        let (c, _) = controller();
        check_batch(&c, &xs)?;
        // With a b* floor near b*(0), some inputs fail: the batch stops at the first.
        let p = VehicleParams::load(&common::paper_vehicle()).unwrap();
        let model = VehicleModel::new(&p);
        let gains = DorsalOnlyGains { min_b_star_fraction: 0.98, ..DorsalOnlyGains::default() };
        let strict = DorsalOnlyController::new(model.clone(), &analyze(&model).unwrap(), gains).unwrap();
        check_batch(&strict, &xs)?;
    }
}

#[test]
fn batched_commands_stop_at_the_first_failure() {
    use diveplane::control::DepthLaw;
    let p = VehicleParams::load(&common::paper_vehicle()).unwrap();
    let model = VehicleModel::new(&p);
    let gains = DorsalOnlyGains { min_b_star_fraction: 0.98, ..DorsalOnlyGains::default() };
    let strict = DorsalOnlyController::new(model.clone(), &analyze(&model).unwrap(), gains).unwrap();
    // At rest b* is b*(0), which passes; sinking and pitched, it falls below the floor.
    let xs: Vec<[f64; 4]> =
        (0..10).map(|i| if i < 5 || i % 2 == 0 { [0.5, 0.0, 0.0, 0.0] } else { [0.5, -0.15, 0.0, 0.1] }).collect();
    let failures = inputs(&xs).iter().filter(|input| strict.command(input, &mut [0.0]).is_err()).count();
    assert!(failures > 0 && failures < xs.len(), "{failures} of {} fail", xs.len());
    check_batch(&strict, &xs).unwrap();
}
