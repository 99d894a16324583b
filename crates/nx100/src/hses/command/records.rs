//! The status records a client reads (§4.1–§4.5) and the position record.

use super::*;

/// A read-only record: status, alarms, job, axes, times, system information (§4.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Record {
    /// 0x70 current alarm (instance 1-4), 60 B.
    Alarm,
    /// 0x71 alarm history, 60 B.
    AlarmHistory,
    /// 0x72 status, 8 B.
    Status,
    /// 0x73 executing job (instance = task), 44 B.
    ExecutingJob,
    /// 0x74 axis configuration, 32 B.
    AxisConfig,
    /// 0x75 robot position (1-8 pulse, 101-108 cartesian), 52 B.
    Position,
    /// 0x76 position error, 8 × i32 pulses.
    PositionError,
    /// 0x77 torque, 8 × i32 (ratio to rated).
    Torque,
    /// 0x88 management time, 28 B.
    ManagementTime,
    /// 0x89 system information, 48 B.
    SystemInfo,
    /// 0x30A alarm with sub-code strings, 268 B.
    AlarmDetailed,
    /// 0x30B alarm history with sub-code strings, 268 B.
    AlarmHistoryDetailed,
    /// 0x411 encoder temperature, 8 × i32 °C.
    EncoderTemperature,
    /// 0x412 regenerative power, 104 B (layout unknown).
    RegenerativePower,
    /// 0x413 converter temperature, 24 B.
    ConverterTemperature,
}

impl Record {
    /// Every record, in command order.
    pub const ALL: [Record; 15] = [
        Record::Alarm,
        Record::AlarmHistory,
        Record::Status,
        Record::ExecutingJob,
        Record::AxisConfig,
        Record::Position,
        Record::PositionError,
        Record::Torque,
        Record::ManagementTime,
        Record::SystemInfo,
        Record::AlarmDetailed,
        Record::AlarmHistoryDetailed,
        Record::EncoderTemperature,
        Record::RegenerativePower,
        Record::ConverterTemperature,
    ];

    /// The command number.
    pub fn command(self) -> u16 {
        match self {
            Record::Alarm => 0x70,
            Record::AlarmHistory => 0x71,
            Record::Status => 0x72,
            Record::ExecutingJob => 0x73,
            Record::AxisConfig => 0x74,
            Record::Position => 0x75,
            Record::PositionError => 0x76,
            Record::Torque => 0x77,
            Record::ManagementTime => 0x88,
            Record::SystemInfo => 0x89,
            Record::AlarmDetailed => 0x30A,
            Record::AlarmHistoryDetailed => 0x30B,
            Record::EncoderTemperature => 0x411,
            Record::RegenerativePower => 0x412,
            Record::ConverterTemperature => 0x413,
        }
    }
    pub(crate) fn from_command(c: u16) -> Option<Record> {
        Record::ALL.into_iter().find(|r| r.command() == c)
    }
    /// Field widths of elements 1..=n; the whole record is their concatenation.
    pub fn elements(self) -> &'static [usize] {
        match self {
            Record::Alarm | Record::AlarmHistory => &[4, 4, 4, 16, 32],
            Record::Status => &[4, 4],
            Record::ExecutingJob => &[32, 4, 4, 4],
            Record::Position => &[4; 13],
            Record::AxisConfig
            | Record::PositionError
            | Record::Torque
            | Record::EncoderTemperature => &[4; 8],
            Record::ManagementTime => &[16, 12],
            Record::SystemInfo => &[24, 16, 8],
            Record::AlarmDetailed | Record::AlarmHistoryDetailed => &[4, 4, 4, 16, 32, 16, 96, 96],
            // Read whole only (attribute 1 or 0).
            Record::RegenerativePower => &[104],
            Record::ConverterTemperature => &[24],
        }
    }
    /// The reply size for `element` (0 = whole record); `None` for an element that does not exist.
    pub fn reply_size(self, element: u8) -> Option<usize> {
        let e = self.elements();
        match element {
            0 => Some(e.iter().sum()),
            n if e.len() == 1 && n == 1 => Some(e[0]),
            n => e.get(n as usize - 1).copied(),
        }
    }
    /// Byte range of `element` inside the whole record.
    pub fn element_range(self, element: u8) -> Option<core::ops::Range<usize>> {
        let e = self.elements();
        if element == 0 || (e.len() == 1 && element == 1) {
            return Some(0..e.iter().sum());
        }
        let i = element as usize - 1;
        let len = *e.get(i)?;
        let start: usize = e[..i].iter().sum();
        Some(start..start + len)
    }
}

/// A robot position record (§4.4): 13 × i32.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Position {
    /// 0 pulse, 16 base, 17 robot, 18 tool, 19 user.
    pub data_type: u32,
    /// Figure word (stored and echoed unchanged).
    pub figure: u32,
    /// Tool number.
    pub tool: u32,
    /// User frame.
    pub user_frame: u32,
    /// Extended figure.
    pub extended_figure: u32,
    /// Axes: pulses, or X Y Z (µm) Rx Ry Rz (0.0001°) and two more words.
    pub axes: [i32; 8],
}

impl Position {
    /// Size on the wire.
    pub const SIZE: usize = 52;

    /// A base-frame cartesian position from mm and degrees; `None` if a value does not fit.
    pub fn base_mm_deg(xyz_mm: [f64; 3], rxyz_deg: [f64; 3], tool: u32) -> Option<Position> {
        let mut axes = [0i32; 8];
        for i in 0..3 {
            axes[i] = Micrometres::from_mm(xyz_mm[i])?.0;
            axes[3 + i] = TenThousandthDeg::from_deg(rxyz_deg[i])?.0;
        }
        Some(Position {
            data_type: 16,
            tool,
            axes,
            ..Position::default()
        })
    }

    /// X Y Z in mm and Rx Ry Rz in degrees (cartesian types only).
    pub fn mm_deg(&self) -> ([f64; 3], [f64; 3]) {
        (
            [0, 1, 2].map(|i| Micrometres(self.axes[i]).mm()),
            [3, 4, 5].map(|i| TenThousandthDeg(self.axes[i]).deg()),
        )
    }

    pub(crate) fn encode(&self, out: &mut Vec<u8>) {
        for w in [
            self.data_type,
            self.figure,
            self.tool,
            self.user_frame,
            self.extended_figure,
        ] {
            out.extend_from_slice(&w.to_le_bytes());
        }
        for a in self.axes {
            out.extend_from_slice(&a.to_le_bytes());
        }
    }

    /// Decodes exactly 52 bytes.
    pub fn decode(b: &[u8]) -> Option<Position> {
        if b.len() != Self::SIZE {
            return None;
        }
        let w = |i: usize| u32::from_le_bytes([b[4 * i], b[4 * i + 1], b[4 * i + 2], b[4 * i + 3]]);
        Some(Position {
            data_type: w(0),
            figure: w(1),
            tool: w(2),
            user_frame: w(3),
            extended_figure: w(4),
            axes: std::array::from_fn(|k| w(5 + k) as i32),
        })
    }
}
