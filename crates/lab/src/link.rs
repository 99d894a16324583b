//! The robot links the plant can be driven through: each a documented parameter set of the
//! plant's servo (command period, transport delay, servo lag or move profile, replace-or-wait).
//! A streamed setpoint is reached linearly over one command period, so command-to-feedback is
//! delay + period + lag.
//!
//! | profile | period | delay | lag / move | semantics | models |
//! |---|---|---|---|---|---|
//! | `stream-1khz` | 1 ms | 6 ms | 8 ms lag | replace | the project's plant until now: better than any documented Yaskawa interface |
//! | `rt-4ms` | 4 ms | 4 ms | 8 ms lag | replace | a real-time streaming interface at 4 ms (MotoROS2's class) |
//! | `hses-step` | — | 10 ms | 3 m/s², 250 mm/s, 24 ms settle | wait | HSES move commands: the next move once "running" has cleared, 45.5 ms for a 0.1 mm step, 70 ms for 1 mm (by the profile's formula) |
//! | `slow-150ms` | 50 ms | 70 ms | 30 ms lag | replace | 20 Hz streaming with ≈ 150 ms command-to-feedback (public DX100/DX200 reports) |

use cellsim::{MoveProfile, ServoConfig, ServoMotion};

/// A named link profile.
// Serialised under the names the CLI and the study specs accept (serde's kebab-case would write
// `stream1-khz`, `rt4-ms`, `slow150-ms`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub enum LinkProfile {
    /// 1 kHz streaming, 6 ms delay, 8 ms lag, replace.
    #[default]
    #[serde(rename = "stream-1khz")]
    Stream1Khz,
    /// 4 ms streaming, 4 ms delay, 8 ms lag, replace.
    #[serde(rename = "rt-4ms")]
    Rt4Ms,
    /// Move-and-wait at the controller's acceleration.
    #[serde(rename = "hses-step")]
    HsesStep,
    /// 20 Hz streaming, 150 ms command-to-feedback.
    #[serde(rename = "slow-150ms")]
    Slow150Ms,
}

cellctl_runtime::named_enum!(LinkProfile, "link profile", {
    Stream1Khz => "stream-1khz",
    Rt4Ms => "rt-4ms",
    HsesStep => "hses-step",
    Slow150Ms => "slow-150ms",
});

impl LinkProfile {
    /// CLI/JSON name.
    pub fn name(self) -> &'static str {
        cellctl_runtime::named::Named::name(self)
    }

    /// The plant's servo for this link.
    pub fn servo(self) -> ServoConfig {
        match self {
            LinkProfile::Stream1Khz => ServoConfig::default(),
            LinkProfile::Rt4Ms => ServoConfig {
                lag_s: 0.008,
                delay_s: 0.004,
                command_period_s: 0.004,
                motion: ServoMotion::Replace,
            },
            LinkProfile::HsesStep => ServoConfig {
                lag_s: 0.0,
                delay_s: 0.010,
                command_period_s: 0.0,
                motion: ServoMotion::MoveAndWait(MoveProfile {
                    accel_m_s2: 3.0,
                    speed_m_s: 0.25,
                    settle_s: 0.024,
                }),
            },
            LinkProfile::Slow150Ms => ServoConfig {
                lag_s: 0.030,
                delay_s: 0.070,
                command_period_s: 0.050,
                motion: ServoMotion::Replace,
            },
        }
    }
}
