//! The steady current (`kind = "current"`) against a closed form: in a uniform current
//! the motion relative to the water is the still-water motion (Galilean invariance), so
//! with the same camber `w - w_c`, `q` and `theta` follow the still-water trajectory and
//! the depth gains `w_c ∫ cos(theta) dt` (exactly for a body with z_G = 0; to the order of
//! the small-angle projection otherwise). Then the scenario-file side: the tagged table,
//! composition with a sea, and the refusals.

use diveplane::disturbance::current::SteadyCurrent;
use diveplane::disturbance::{Disturbance, DisturbanceKind, SeaBody};
use diveplane::scenario::Scenario;
use diveplane::vehicle::{Forcing, VehicleModel, VehicleParams};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn rk4(f: impl Fn(&[f64; 5]) -> [f64; 5], mut x: [f64; 5], h: f64, steps: usize) -> Vec<[f64; 5]> {
    let add = |a: &[f64; 5], b: &[f64; 5], s: f64| std::array::from_fn::<f64, 5, _>(|i| a[i] + s * b[i]);
    let mut out = vec![x];
    for _ in 0..steps {
        let k1 = f(&x);
        let k2 = f(&add(&x, &k1, h / 2.0));
        let k3 = f(&add(&x, &k2, h / 2.0));
        let k4 = f(&add(&x, &k3, h));
        x = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        out.push(x);
    }
    out
}

/// The largest deviation of (w - w_c, q, theta) from the still-water trajectory, and of
/// the depth from the still-water depth plus the drift, over 20 s at a fixed camber.
fn deviation_from_still_water(params: &VehicleParams, w_c: f64) -> ([f64; 4], f64) {
    let m = VehicleModel::new(params);
    let current = SteadyCurrent { vertical_m_s: w_c }.build(&SeaBody::default()).unwrap();
    let delta = 0.004;
    // As the closed loop applies a flow: its excitation beside the camber, the right-hand
    // side in the flow. The fifth state integrates cos(theta).
    let in_current = |x: &[f64; 5]| {
        let flow = current.flow(0.0, x[0]).unwrap();
        let (heave, pitch) = m.flow_excitation(&flow);
        let forcing = m.camber_forcing(delta, Forcing { heave, pitch, zdot_fluid: 0.0 });
        let d = m.rhs_in_flow([x[0], x[1], x[2], x[3]], forcing, &flow);
        [d[0], d[1], d[2], d[3], x[3].cos()]
    };
    let still = |x: &[f64; 5]| {
        let d = m.rhs([x[0], x[1], x[2], x[3]], m.camber_forcing(delta, Forcing::default()));
        [d[0], d[1], d[2], d[3], x[3].cos()]
    };
    let (h, n) = (1e-3, 20_000);
    let a = rk4(in_current, [0.5, w_c, 0.0, 0.0, 0.0], h, n);
    let b = rk4(still, [0.5, 0.0, 0.0, 0.0, 0.0], h, n);
    let mut dev = [0.0f64; 4];
    let mut theta_max = 0.0f64;
    for (k, (xa, xb)) in a.iter().zip(&b).enumerate() {
        // Exact invariance (the current fixed in the earth frame) moves the body by w_c t;
        // the projection on the heave axis differs from it by w_c ∫(1 - cos theta) dt.
        let t = k as f64 * h;
        let projection = w_c * (t - xb[4]);
        assert!((xa[0] - xb[0] - w_c * t).abs() <= projection + 1e-9 + 1e-3 * w_c * t);
        let d = [xa[0] - xb[0] - w_c * xb[4], xa[1] - w_c - xb[1], xa[2] - xb[2], xa[3] - xb[3]];
        for i in 0..4 {
            dev[i] = dev[i].max(d[i].abs());
        }
        theta_max = theta_max.max(xb[3].abs());
    }
    (dev, theta_max)
}

#[test]
fn in_a_current_the_motion_relative_to_the_water_is_the_still_water_motion() {
    let mut params = VehicleParams::load(&root().join("vehicles/physical.toml")).unwrap();
    let w_c = 0.12;
    // Exact for a body whose centre of gravity is on its axis: every term of Eq. (1) but
    // the rigid-body m z_G w q acts on the velocity relative to the water.
    let shipped_zg = params.mass.z_gb.value;
    params.mass.z_gb.value = 0.0;
    let (dev, theta_max) = deviation_from_still_water(&params, w_c);
    assert!(dev.iter().all(|d| *d < 1e-10), "{dev:?}");
    // The camber pitched the body, so cos(theta) was not 1 throughout.
    assert!(theta_max > 0.01, "theta reached only {theta_max}");
    // With z_G, the rigid-body m z_G w q sees the absolute w. In exact body axes a current
    // fixed in the earth frame turns with theta, which would cancel it; the small-angle
    // projection (w_c on the heave axis, the same the seas use) does not, and leaves a
    // difference of order m z_G w_c q: under 0.1 % of the drift and of the pitch here.
    params.mass.z_gb.value = shipped_zg;
    let (dev, theta_max) = deviation_from_still_water(&params, w_c);
    assert!(shipped_zg != 0.0 && dev[3] > 0.0);
    let drift = w_c * 20.0;
    assert!(dev[0] < 1e-3 * drift && dev[3] < 1e-3 * theta_max, "{dev:?} against {drift} m, {theta_max} rad");
}

/// A scenario file beside the physical scenarios, with `extra` appended.
fn scenario(dir: &Path, name: &str, extra: &str) -> PathBuf {
    let base = std::fs::read_to_string(root().join("scenarios/physical/fig3_nominal.toml")).unwrap();
    let vehicle = root().join("vehicles/physical.toml");
    let text =
        base.lines()
            .map(|l| {
                if l.starts_with("vehicle") {
                    format!("vehicle = {:?}", vehicle.display().to_string())
                } else {
                    l.into()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
    let path = dir.join(name);
    std::fs::write(&path, format!("{text}\n{extra}\n")).unwrap();
    path
}

fn refusal(path: &Path) -> String {
    Scenario::load(path).unwrap_err().to_string()
}

#[test]
fn scenario_files_choose_and_compose_disturbances_by_kind() {
    let dir = std::env::temp_dir().join(format!("diveplane-current-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let d = dir.as_path();
    let current = scenario(d, "current.toml", "[disturbance]\nkind = \"current\"\nvertical_m_s = 0.05\n");
    let s = Scenario::load(&current).unwrap();
    assert_eq!(s.closed_loop.disturbance().describe(), "current 0.05 m/s down");
    // Eq. (13) holds the depth in the current: the adaptation takes up the steady load.
    let run = s.run().unwrap();
    let calm = Scenario::load(&scenario(d, "calm.toml", "")).unwrap().run().unwrap();
    let tail_error = |r: &diveplane::scenario::RunResult| {
        r.samples.iter().filter(|x| x.t > 30.0).map(|x| (x.z - 1.0).abs()).fold(0.0f64, f64::max)
    };
    assert!(tail_error(&run) < 0.01, "depth error {} m after 30 s", tail_error(&run));
    let mean_camber = |r: &diveplane::scenario::RunResult| {
        let tail: Vec<f64> = r.samples.iter().filter(|x| x.t > 30.0).map(|x| x.delta).collect();
        tail.iter().sum::<f64>() / tail.len() as f64
    };
    assert!(
        (mean_camber(&run) - mean_camber(&calm)).abs() > 1e-5,
        "the current's load needs its own camber: {} vs {}",
        mean_camber(&run),
        mean_camber(&calm)
    );

    let both = "[[disturbance]]\nkind = \"sea\"\nhs_m = 0.2\ntp_s = 3.0\n\n[[disturbance]]\nkind = \"current\"\nvertical_m_s = -0.05\n";
    let s = Scenario::load(&scenario(d, "both.toml", both)).unwrap();
    assert_eq!(s.closed_loop.disturbance().describe(), "JONSWAP Hs 0.2 m, Tp 3 s, head sea + current 0.05 m/s up");
    assert_eq!(s.closed_loop.disturbance().parts().len(), 2);

    let cases = [
        ("bad.toml", "[disturbance]\nkind = \"current\"\nvertical_m_s = 2.0\n", "disturbance.vertical_m_s"),
        ("unknown.toml", "[disturbance]\nkind = \"tsunami\"\n", "tsunami"),
        ("field.toml", "[disturbance]\nkind = \"current\"\nvertical = 0.1\n", "vertical"),
        (
            "mixed.toml",
            "[[disturbance]]\nkind = \"current\"\nvertical_m_s = 0.01\n[[disturbance]]\nkind = \"wave\"\nfrequency_rad_s = 5.8\ndecay_per_m = 0.1\nforce_amplitude_n = 0.3\nforce_phase_deg = 0\nmoment_amplitude_nm = 0.3\nmoment_phase_deg = 0\nfluid_velocity_amplitude_m_s = 0.03\nfluid_velocity_phase_deg = 0\n",
            "disturbance[1].kind",
        ),
        (
            "depths.toml",
            "[[disturbance]]\nkind = \"sea\"\n[[disturbance]]\nkind = \"sea\"\nmean_depth_m = 3.0\n",
            "disturbance[1].mean_depth_m",
        ),
        (
            // Each sea alone leaves the body below its crest; together they do not.
            "crests.toml",
            "[[disturbance]]\nkind = \"sea\"\nhs_m = 1.0\nmean_depth_m = 1.2\n[[disturbance]]\nkind = \"sea\"\nhs_m = 1.0\nseed = 2\nmean_depth_m = 1.2\n",
            "disturbance[1].mean_depth_m",
        ),
        ("twice.toml", "[sea]\nhs_m = 0.2\n[disturbance]\nkind = \"current\"\nvertical_m_s = 0.01\n", "[sea] is its one-table shorthand"),
    ];
    for (name, extra, expect) in cases {
        let e = refusal(&scenario(d, name, extra));
        assert!(e.contains(expect), "{name}: {e}");
        assert!(!e.contains('\n'), "{name}: one line: {e}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
