use super::*;

#[test]
fn ratio_panels_check_shapes_and_draw_the_reference() {
    let x = [0.9, 1.0, 1.1];
    let good = [Curve {
        label: "ζ × 1",
        x: &x,
        y: &[0.2, 0.0, 0.2],
    }];
    let f = ratio_panels(
        "t",
        "k",
        "ρ",
        &[RatioPanel {
            title: "10 s",
            curves: &good,
            marks: &[0.79],
            marks_label: "paper",
        }],
    )
    .unwrap();
    assert_eq!(f.panels.len(), 1);
    assert_eq!(f.panels[0].hlines[0].values, vec![1.0]);
    assert_eq!(f.panels[0].hlines[1].values, vec![0.79]);
    let bad = [Curve {
        label: "ζ × 2",
        x: &x,
        y: &[0.2],
    }];
    let e = ratio_panels(
        "t",
        "k",
        "ρ",
        &[RatioPanel {
            title: "20 s",
            curves: &bad,
            marks: &[],
            marks_label: "",
        }],
    )
    .unwrap_err();
    assert!(e.to_string().contains("'ζ × 2' of '20 s'"), "{e}");
}

#[test]
fn shapes_are_checked_with_names() {
    let t = [0.0, 1.0];
    let two = vec![vec![0.0, 1.0], vec![0.0, 1.0]];
    let traces = Traces {
        label: "plan",
        t: &t,
        channels: &two,
    };
    let err = motor_torques(&["a", "b", "c"], &traces, &[1.0, 1.0, 1.0]).unwrap_err();
    assert!(err.to_string().contains("'plan'"), "{err}");
    let err = motor_torques(&["a", "b"], &traces, &[1.0, -2.0]).unwrap_err();
    assert!(err.to_string().contains("joint 'b'"), "{err}");
    let short = vec![vec![0.0], vec![0.0, 1.0]];
    let bad = Traces {
        channels: &short,
        ..traces
    };
    assert!(joint_angles(&["a", "b"], &traces, &[bad], None).is_err());
}

#[test]
fn torque_panels_state_peak_and_share_of_limit() {
    let t = [0.0, 1.0, 2.0];
    let ch = vec![vec![0.0, -37.5, 10.0]];
    let traces = Traces {
        label: "plan",
        t: &t,
        channels: &ch,
    };
    let f = motor_torques(&["left_w0"], &traces, &[50.0]).unwrap();
    assert_eq!(f.panels[0].title, "left_w0: peak 37.5 N·m, 75 % of limit");
    assert_eq!(f.panels[0].hlines[0].values, vec![-50.0, 50.0]);
}

#[test]
fn equal_base_limits_share_one_entry() {
    let l = symmetric_limits(&[1500.0, 1500.0, 1500.0], "N·m");
    assert_eq!(l.label, "limit ±1500 N·m");
    assert_eq!(l.values, vec![-1500.0, 1500.0]);
    let l = symmetric_limits(&[1.0, 2.0, 1.0], "N");
    assert_eq!(l.values.len(), 4);
}

#[test]
fn the_envelope_is_the_windowed_maximum_of_the_magnitude() {
    let v: Vec<f64> = (0..200).map(|k| ((k * 37) % 23) as f64 - 11.0).collect();
    for half in [0, 1, 5, 30] {
        let e = envelope(&v, half);
        for (k, got) in e.iter().enumerate() {
            let lo = k.saturating_sub(half);
            let hi = (k + half).min(v.len() - 1);
            let brute = v[lo..=hi].iter().fold(0.0f64, |m, x| m.max(x.abs()));
            assert_eq!(*got, brute, "k = {k}, half = {half}");
        }
    }
    let e = envelope(&[1.0, f64::NAN, -3.0], 1);
    assert_eq!(e[0], 1.0);
    assert!(e[1].is_nan());
    assert_eq!(e[2], 3.0);
}

#[test]
fn significant_digits() {
    assert_eq!(short(0.0400), "0.04");
    assert_eq!(short(1500.0), "1500");
    assert_eq!(short(0.3), "0.3");
    assert_eq!(sig3(49.96), "50.0");
    assert_eq!(sig3(0.012345), "0.0123");
    assert_eq!(sig3(1500.0), "1500");
    assert_eq!(sig3(-2.5), "\u{2212}2.50");
}
