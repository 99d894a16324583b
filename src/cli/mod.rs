//! The command line: one module per area.

pub mod bench;
pub mod demo;
pub mod emulate;
pub mod experiment;
pub mod fuzzy;
pub mod live_demo;
pub mod log;
pub mod paper;
pub mod plan;
pub mod report;
pub mod robot;
pub mod run;

pub mod sensor;
pub mod tune;

/// A clap parser for a library enumeration chosen by name: its names are listed in `--help` and in
/// the error for an unknown one.
pub fn named<T: cellctl_runtime::named::Named + Clone + Send + Sync + std::str::FromStr>(
) -> impl clap::builder::TypedValueParser<Value = T>
where
    <T as std::str::FromStr>::Err: std::error::Error + Send + Sync + 'static,
{
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(T::ALL.iter().map(|v| v.name()))
        .try_map(|s| s.parse::<T>())
}
