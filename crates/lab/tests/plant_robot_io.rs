//! The emulated plant's vacuum follows the network input byte and bit its wiring names, and
//! ignores the rest of the I/O table.

use cellctl_lab::link::LinkProfile;
use cellctl_lab::plantrobot::for_scenario;
use cellctl_lab::scenarios::Scenario;
use cellctl_runtime::config::LoopConfig;
use nx100::emulator::RobotModel;

#[test]
fn the_plant_holds_its_part_on_the_wired_bit_only() {
    let io = LoopConfig::from_toml("[io]\nvacuum_byte = 2710\nvacuum_bit = 3\n", "wiring.toml")
        .expect("valid")
        .io;
    let mut robot = for_scenario(
        Scenario::Hammer,
        None,
        None,
        1,
        None,
        LinkProfile::default(),
        0.0,
    )
    .expect("plant")
    .with_io(io);
    robot.io_changed(2710, 0b0000_1000);
    assert!(robot.plant().vacuum());
    // The default byte, and other bits of the wired one, are not the valve.
    robot.io_changed(2701, 0);
    assert!(robot.plant().vacuum());
    robot.io_changed(2710, 0b0000_0001);
    assert!(!robot.plant().vacuum());
    robot.io_changed(2701, 1);
    assert!(!robot.plant().vacuum());
}
