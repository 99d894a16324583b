//! Loop configuration: defaults, unknown fields, ranges.

use cellctl_runtime::config::LoopConfig;

#[test]
fn empty_config_is_all_defaults() {
    assert_eq!(
        LoopConfig::from_toml("", "x.toml").unwrap(),
        LoopConfig::default()
    );
}

#[test]
fn unknown_fields_are_rejected_by_name() {
    let err = LoopConfig::from_toml("[safety]\nmax_forse_n = 3\n", "cell/loop.toml")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("cell/loop.toml") && err.contains("max_forse_n"),
        "{err}"
    );
}

#[test]
fn out_of_range_values_name_the_field() {
    let err = LoopConfig::from_toml("[conditioning]\nlowpass_hz = -5\n", "l.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("conditioning.lowpass_hz"), "{err}");
    let err = LoopConfig::from_toml("[schedule]\ncontroller_every = 0\n", "l.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("schedule"), "{err}");
}

#[test]
fn a_partial_config_overrides_only_what_it_names() {
    let c = LoopConfig::from_toml(
        "[controller]\nkind = \"pi\"\nsetpoint = [0, 0, 8, 0, 0, 0]\n",
        "l.toml",
    )
    .unwrap();
    assert_eq!(
        c.controller.kind,
        cellctl_runtime::config::ControllerKind::Pi
    );
    assert_eq!(c.controller.setpoint[2], 8.0);
    assert_eq!(c.safety, LoopConfig::default().safety);
}
