//! The conditioning chain against references it does not share code with: nalgebra's quaternion
//! rotation (bit for bit: the force loop's logs depend on it), a rotation matrix built from Euler
//! angles in the test, the static equilibrium of a tool hanging from the sensor, and the
//! Butterworth filter's closed-form frequency response.

use ft_conditioning::{
    Biquad, Conditioner, ConditioningError, Orientation, ToolLoad, GRAVITY_M_S2,
};
use nalgebra::{UnitQuaternion, Vector3};

fn orientation(q: &UnitQuaternion<f64>) -> Orientation {
    Orientation::new(q.w, q.i, q.j, q.k).expect("unit")
}

/// R = Rz(yaw)·Ry(pitch)·Rx(roll), written out in the test.
fn rotation_matrix(roll: f64, pitch: f64, yaw: f64) -> [[f64; 3]; 3] {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

const ANGLES: [(f64, f64, f64); 6] = [
    (0.0, 0.0, 0.0),
    (std::f64::consts::PI, 0.0, 0.0),
    (3.0, 0.1, 0.2),
    (2.0, -0.5, 1.0),
    (-1.2, 1.4, -2.9),
    (0.3, -0.7, 0.05),
];

#[test]
fn the_inverse_rotation_gives_nalgebras_bits() {
    for &(r, p, y) in &ANGLES {
        let q = UnitQuaternion::from_euler_angles(r, p, y);
        for v in [[0.0, 0.0, -7.8], [1.5, -2.25, 3.0], [1e-3, 4e2, -0.7]] {
            let theirs = q.inverse_transform_vector(&Vector3::from(v));
            let ours = orientation(&q).inverse_rotate(v);
            for i in 0..3 {
                assert_eq!(ours[i].to_bits(), theirs[i].to_bits(), "{r} {p} {y} {v:?}");
            }
        }
    }
}

#[test]
fn gravity_load_matches_a_hanging_tool_in_equilibrium() {
    // A tool of mass m hangs from the sensor; in the sensor frame the sensor must carry its weight
    // Rᵀ·(0, 0, −m g) and the moment of that weight about the sensor origin, c × F.
    let tool = ToolLoad::new(1.3, [0.02, -0.01, 0.07]).unwrap();
    for &(r, p, y) in &ANGLES {
        let m = rotation_matrix(r, p, y);
        let w = -tool.mass_kg * GRAVITY_M_S2;
        // Rᵀ·(0, 0, w): the third row of R, times w.
        let f = [m[2][0] * w, m[2][1] * w, m[2][2] * w];
        let c = tool.com_m;
        let moment = [
            c[1] * f[2] - c[2] * f[1],
            c[2] * f[0] - c[0] * f[2],
            c[0] * f[1] - c[1] * f[0],
        ];
        let q = UnitQuaternion::from_euler_angles(r, p, y);
        let g = tool.gravity_wrench(&orientation(&q));
        for i in 0..3 {
            assert!((g[i] - f[i]).abs() < 1e-12, "F {i}: {g:?} vs {f:?}");
            assert!((g[3 + i] - moment[i]).abs() < 1e-12, "M {i}: {g:?}");
        }
        let norm = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        assert!((norm - tool.mass_kg * GRAVITY_M_S2).abs() < 1e-12);
    }
}

#[test]
fn a_tared_tool_reads_zero_in_any_orientation_and_a_push_with_its_sign() {
    let tool = ToolLoad::new(1.2, [0.01, -0.02, 0.06]).unwrap();
    let bias = [0.3, -0.2, 1.0, 0.01, 0.02, -0.03];
    let mut c = Conditioner::new(tool, 50.0, 8000.0).unwrap();
    c.tare(100);
    let q0 = orientation(&UnitQuaternion::from_euler_angles(3.0, 0.1, 0.2));
    for _ in 0..100 {
        let g = tool.gravity_wrench(&q0);
        let raw: [f64; 6] = std::array::from_fn(|i| g[i] + bias[i]);
        c.push(&raw, &q0).unwrap();
    }
    assert!(!c.taring());
    for (b, want) in c.bias().iter().zip(bias) {
        assert!((b - want).abs() < 1e-12);
    }
    let q1 = orientation(&UnitQuaternion::from_euler_angles(2.0, -0.5, 1.0));
    let mut out = [1.0; 6];
    for _ in 0..2000 {
        let g = tool.gravity_wrench(&q1);
        let raw: [f64; 6] = std::array::from_fn(|i| g[i] + bias[i]);
        out = c.push(&raw, &q1).unwrap();
    }
    assert!(out.iter().all(|v| v.abs() < 1e-9), "{out:?}");
    // The environment pushes the tool with 5 N along the sensor's −z: the sensor reads −5 N
    // (external load), the contact wrench the tool applies is +5 N.
    for _ in 0..4000 {
        let g = tool.gravity_wrench(&q1);
        let mut raw: [f64; 6] = std::array::from_fn(|i| g[i] + bias[i]);
        raw[2] -= 5.0;
        out = c.push(&raw, &q1).unwrap();
    }
    assert!((out[2] - 5.0).abs() < 1e-9, "{out:?}");
}

#[test]
fn the_butterworth_section_follows_its_closed_form_response() {
    // Bilinear-transformed 2nd-order Butterworth: |H(e^{jωT})| = 1 / sqrt(1 + (tan(ωT/2)/tan(ω_cT/2))⁴).
    let fs = 8000.0;
    let fc = 100.0;
    for f in [10.0f64, 50.0, 100.0, 300.0, 1000.0, 2500.0] {
        let mut b = Biquad::lowpass(fc, fs);
        let n = (40.0 * fs / f.min(fc)) as usize;
        let mut peak: f64 = 0.0;
        for k in 0..n {
            let x = (2.0 * std::f64::consts::PI * f * k as f64 / fs).sin();
            let y = b.push(x);
            if k > n / 2 {
                peak = peak.max(y.abs());
            }
        }
        let ratio = (std::f64::consts::PI * f / fs).tan() / (std::f64::consts::PI * fc / fs).tan();
        let want = 1.0 / (1.0 + ratio.powi(4)).sqrt();
        // The sampled peak misses the true one by at most the phase step.
        let tol = 1e-3 + want * (1.0 - (std::f64::consts::PI * f / fs).cos());
        assert!((peak - want).abs() < tol, "{f} Hz: {peak} vs {want}");
    }
    // DC: unit gain, and the first sample primes the state (no start-up transient).
    let mut b = Biquad::lowpass(fc, fs);
    assert!((b.push(2.5) - 2.5).abs() < 1e-12);
}

#[test]
fn bad_input_is_refused_and_changes_nothing() {
    let tool = ToolLoad::new(0.5, [0.0; 3]).unwrap();
    let mut c = Conditioner::new(tool, 50.0, 1000.0).unwrap();
    let q = Orientation::IDENTITY;
    let before = c.push(&[0.0, 0.0, -4.9, 0.0, 0.0, 0.0], &q).unwrap();
    let kept = c;
    let e = c
        .push(&[0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0], &q)
        .unwrap_err();
    assert!(
        matches!(e, ConditioningError::NonFiniteSample { axis: 2, .. }),
        "{e}"
    );
    assert_eq!(c, kept);
    assert_eq!(c.filtered(), before);
    assert!(Orientation::new(1.0, 0.1, 0.0, 0.0).is_err());
    assert!(Orientation::new(f64::NAN, 0.0, 0.0, 0.0).is_err());
    assert!(ToolLoad::new(-1.0, [0.0; 3]).is_err());
    assert!(ToolLoad::new(1.0, [0.0, f64::INFINITY, 0.0]).is_err());
    assert!(Conditioner::new(tool, 0.0, 1000.0).is_err());
    assert!(Conditioner::new(tool, 50.0, f64::NAN).is_err());
    assert!(c
        .set_tool(ToolLoad {
            mass_kg: f64::NAN,
            com_m: [0.0; 3]
        })
        .is_err());
    assert_eq!(c, kept);
    let text = e.to_string();
    assert!(text.contains("axis 2") && text.contains("finite"), "{text}");
}
