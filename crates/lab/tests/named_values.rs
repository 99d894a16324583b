//! One name per thing: every value of every named enumeration is written (JSON, TOML, logs,
//! Display) under the one name its parsers (the CLI, loop configurations, study specs, Python)
//! accept.

use std::fmt::Debug;
use std::str::FromStr;

use cellctl_runtime::named::Named;

/// The value's name in JSON, in Display and through FromStr are one.
fn written_as_named<T>()
where
    T: Named + serde::Serialize + FromStr + PartialEq + Debug + std::fmt::Display,
{
    for &v in T::ALL {
        let json = serde_json::to_value(v).unwrap();
        assert_eq!(
            json,
            serde_json::Value::String(v.name().into()),
            "{}: {v:?} is written as {json} but named `{}`",
            T::KIND,
            v.name()
        );
        assert_eq!(v.to_string(), v.name(), "{}: Display of {v:?}", T::KIND);
        assert_eq!(
            v.name().parse::<T>().ok(),
            Some(v),
            "{}: `{}` does not parse back",
            T::KIND,
            v.name()
        );
    }
}

/// … and where the value is also read from a file (loop configurations, specs), the reader takes
/// the same name.
fn read_as_named<T>()
where
    T: Named
        + serde::Serialize
        + serde::de::DeserializeOwned
        + FromStr
        + PartialEq
        + Debug
        + std::fmt::Display,
{
    written_as_named::<T>();
    for &v in T::ALL {
        let back: T = serde_json::from_value(serde_json::Value::String(v.name().into()))
            .unwrap_or_else(|e| panic!("{}: `{}` is not read: {e}", T::KIND, v.name()));
        assert_eq!(back, v);
    }
}

#[test]
fn every_named_value_is_written_and_read_under_one_name() {
    use cellctl_runtime::config::{
        AfterContact, ContactAxes, ControllerKind, DefuzzName, RulesName,
    };
    read_as_named::<ControllerKind>();
    read_as_named::<ContactAxes>();
    read_as_named::<RulesName>();
    read_as_named::<DefuzzName>();
    read_as_named::<AfterContact>();
    read_as_named::<cellctl_runtime::safety::FaultCause>();
    read_as_named::<cellctl_runtime::record::Mode>();
    read_as_named::<cellctl_runtime::record::EndReason>();
    written_as_named::<cellctl_runtime::cell::MoveSemantics>();
    written_as_named::<cellctl_lab::scenarios::Scenario>();
    written_as_named::<cellctl_lab::link::LinkProfile>();
    written_as_named::<cellctl_lab::fastplant::PlantKind>();
}

#[test]
fn a_loop_configuration_written_out_reads_back_the_same() {
    // Every enumeration of the loop configuration (controller, rule base, defuzzifier, contact
    // axes, what follows contact) goes through TOML under its name.
    let mut cfg = cellctl_runtime::config::LoopConfig::default();
    cfg.controller.kind = cellctl_runtime::config::ControllerKind::Pi;
    cfg.contact.after = cellctl_runtime::config::AfterContact::HoldThenRelease;
    cfg.contact.axes = cellctl_runtime::config::ContactAxes::All;
    let text = toml::to_string(&cfg).unwrap();
    let back = cellctl_runtime::config::LoopConfig::from_toml(&text, "written").unwrap();
    assert_eq!(back.controller.kind, cfg.controller.kind);
    assert_eq!(back.contact.after, cfg.contact.after);
    assert_eq!(back.contact.axes, cfg.contact.axes);
    assert_eq!(toml::to_string(&back).unwrap(), text);
}
